/* A pair stiffness tabulated by finite elements: its CSV text, and the
 * geometry fingerprint that ties it to one pair of tooth bodies. */
#include <ctype.h>
#include <gsl/gsl_interp.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mesh_internal.h"
#include "spurdyn/mesh.h"

struct spurdyn_fe_stiffness {
    char hash[SPURDYN_GEOMETRY_HASH_LEN];
    double torque; /* [N m] */
    int n;
    double *roll, *k; /* [m], [N/m] */
};

static uint64_t fnv1a(uint64_t h, const char *s)
{
    for (; *s; s++) {
        h ^= (unsigned char)*s;
        h *= 0x100000001b3ull;
    }
    return h;
}

void spurdyn_mesh_geometry_hash(const spurdyn_geometry *g, char out[SPURDYN_GEOMETRY_HASH_LEN])
{
    const spurdyn_gear_params *p = &g->params;
    const double v[] = {p->module,         p->pressure_angle,   p->face_width,
                        p->shift[0],       p->shift[1],         p->addendum_coef,
                        p->dedendum_coef,  p->root_radius_coef, p->bore_radius[0],
                        p->bore_radius[1], p->youngs_modulus,   p->poisson,
                        g->tip_radius[0],  g->tip_radius[1],    g->centre_distance};
    char buf[64];
    snprintf(buf, sizeof buf, "%d,%d", p->teeth[0], p->teeth[1]);
    uint64_t h = fnv1a(0xcbf29ce484222325ull, buf);
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        snprintf(buf, sizeof buf, ",%.17g", v[i]);
        h = fnv1a(h, buf);
    }
    snprintf(out, SPURDYN_GEOMETRY_HASH_LEN, "%016" PRIx64, h);
}

void spurdyn_fe_stiffness_free(spurdyn_fe_stiffness *f)
{
    if (!f)
        return;
    free(f->roll);
    free(f->k);
    free(f);
}

const char *spurdyn_fe_stiffness_hash(const spurdyn_fe_stiffness *f)
{
    return f->hash;
}

double spurdyn_fe_stiffness_torque(const spurdyn_fe_stiffness *f)
{
    return f->torque;
}

int spurdyn_fe_stiffness_points(const spurdyn_fe_stiffness *f)
{
    return f->n;
}

/* The value of a '# name = value' comment line, or NULL. */
static const char *comment_value(const char *line, const char *name)
{
    const char *s = line + 1;
    while (*s == ' ')
        s++;
    size_t n = strlen(name);
    if (strncmp(s, name, n))
        return NULL;
    s += n;
    while (*s == ' ')
        s++;
    if (*s != '=')
        return NULL;
    s++;
    while (*s == ' ')
        s++;
    return s;
}

static spurdyn_status fail(spurdyn_fe_stiffness *f, spurdyn_diagnostic *diag, int line,
                           const char *why)
{
    spurdyn_fe_stiffness_free(f);
    if (line > 0)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "mesh.model",
                                      "finite-element stiffness table, line %d: %s", line, why);
    return spurdyn_diagnostic_set(diag, SPURDYN_ERR_PARSE, "mesh.model",
                                  "finite-element stiffness table: %s", why);
}

spurdyn_status spurdyn_fe_stiffness_parse(const char *csv, spurdyn_fe_stiffness **out,
                                          spurdyn_diagnostic *diag)
{
    if (!csv || !out)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_INVALID_ARG, "", "NULL argument");
    *out = NULL;
    spurdyn_fe_stiffness *f = calloc(1, sizeof *f);
    if (!f)
        return SPURDYN_ERR_NOMEM;
    f->torque = NAN;
    int cap = 0, lineno = 0;
    bool header = false;
    char line[512];
    for (const char *s = csv; *s;) {
        const char *e = strchr(s, '\n');
        size_t len = e ? (size_t)(e - s) : strlen(s);
        lineno++;
        if (len >= sizeof line)
            return fail(f, diag, lineno, "line longer than 511 characters");
        memcpy(line, s, len);
        line[len] = '\0';
        s += len + (e ? 1 : 0);
        while (len && isspace((unsigned char)line[len - 1]))
            line[--len] = '\0';
        if (!len)
            continue;
        const char *v;
        char *end;
        if (line[0] == '#') {
            if ((v = comment_value(line, "geometry_hash"))) {
                size_t n = strlen(v);
                if (n != SPURDYN_GEOMETRY_HASH_LEN - 1 || strspn(v, "0123456789abcdef") != n)
                    return fail(f, diag, lineno, "geometry_hash is not 16 hex digits");
                memcpy(f->hash, v, n + 1);
            } else if ((v = comment_value(line, "torque_Nm"))) {
                f->torque = strtod(v, &end);
                if (end == v || *end || !(f->torque > 0.0 && isfinite(f->torque)))
                    return fail(f, diag, lineno, "torque_Nm is not a positive number");
            }
            continue;
        }
        if (!header) {
            if (strcmp(line, "roll_mm,pair_stiffness_N_per_m"))
                return fail(f, diag, lineno, "the header is not 'roll_mm,pair_stiffness_N_per_m'");
            header = true;
            continue;
        }
        double roll = strtod(line, &end);
        if (end == line || *end != ',')
            return fail(f, diag, lineno, "roll_mm is not a number");
        const char *ks = end + 1;
        double k = strtod(ks, &end);
        if (end == ks || *end)
            return fail(f, diag, lineno, "pair_stiffness_N_per_m is not a number");
        if (!isfinite(roll) || !(k > 0.0 && isfinite(k)))
            return fail(f, diag, lineno, "a roll or stiffness that is not finite and positive");
        if (!(k >= 1.0 && k <= 1e13)) /* the range of a mesh stiffness key */
            return fail(f, diag, lineno, "pair stiffness outside [1, 1e13] N/m");
        roll *= 1e-3;
        if (f->n && !(roll > f->roll[f->n - 1]))
            return fail(f, diag, lineno, "rolls must increase from row to row");
        if (f->n == cap) {
            cap = cap ? 2 * cap : 64;
            double *r = realloc(f->roll, sizeof(double) * (size_t)cap);
            if (r)
                f->roll = r;
            double *kk = r ? realloc(f->k, sizeof(double) * (size_t)cap) : NULL;
            if (!kk) {
                spurdyn_fe_stiffness_free(f);
                return SPURDYN_ERR_NOMEM;
            }
            f->k = kk;
        }
        f->roll[f->n] = roll;
        f->k[f->n++] = k;
    }
    if (!f->hash[0])
        return fail(f, diag, 0, "no '# geometry_hash = ...' line");
    if (isnan(f->torque))
        return fail(f, diag, 0, "no '# torque_Nm = ...' line");
    if (f->n < 5)
        return fail(f, diag, 0, "fewer than 5 rows");
    *out = f;
    return SPURDYN_OK;
}

spurdyn_status mesh_fe_nodes(const spurdyn_fe_stiffness *f, const spurdyn_geometry *g, double h,
                             int n, double *k, spurdyn_diagnostic *diag)
{
    char hash[SPURDYN_GEOMETRY_HASH_LEN];
    spurdyn_mesh_geometry_hash(g, hash);
    if (strcmp(hash, f->hash))
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "mesh.model",
                                      "the finite-element stiffness table is for geometry %s, "
                                      "this design's is %s: the tooth bodies differ (teeth, "
                                      "module, shift, rack, bores, face width or material)",
                                      f->hash, hash);
    /* The nodes may stop short of the path's ends by a fraction of the
     * positions' spacing; beyond that the table would be a guess. */
    const double reach = 0.1 * g->base_pitch, tol = 1e-9;
    if (f->roll[0] < g->roll_A - tol || f->roll[f->n - 1] > g->roll_E + tol)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "mesh.model",
                                      "the finite-element stiffness table runs from %.4f to "
                                      "%.4f mm, outside the path of contact %.4f to %.4f mm",
                                      f->roll[0] * 1e3, f->roll[f->n - 1] * 1e3, g->roll_A * 1e3,
                                      g->roll_E * 1e3);
    if (f->roll[0] > g->roll_A + reach || f->roll[f->n - 1] < g->roll_E - reach)
        return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "mesh.model",
                                      "the finite-element stiffness table runs from %.4f to "
                                      "%.4f mm and leaves more than a tenth of a base pitch of "
                                      "the path (%.4f to %.4f mm) uncovered",
                                      f->roll[0] * 1e3, f->roll[f->n - 1] * 1e3, g->roll_A * 1e3,
                                      g->roll_E * 1e3);
    /* Akima's (1970) local cubic between the nodes: a continuous slope,
     * and a wiggle in one node does not ring through the table as a
     * global spline's would; beyond the end nodes the end's tangent
     * line. */
    gsl_interp *ip = gsl_interp_alloc(gsl_interp_akima, (size_t)f->n);
    gsl_interp_accel *acc = gsl_interp_accel_alloc();
    if (!ip || !acc || gsl_interp_init(ip, f->roll, f->k, (size_t)f->n)) {
        gsl_interp_accel_free(acc);
        gsl_interp_free(ip);
        return SPURDYN_ERR_NOMEM;
    }
    const double lo = f->roll[0], hi = f->roll[f->n - 1];
    const double k_lo = f->k[0], k_hi = f->k[f->n - 1];
    const double d_lo = gsl_interp_eval_deriv(ip, f->roll, f->k, lo, acc);
    const double d_hi = gsl_interp_eval_deriv(ip, f->roll, f->k, hi, acc);
    for (int i = 0; i < n; i++) {
        double s = g->roll_A + i * h;
        if (s <= lo)
            k[i] = k_lo + d_lo * (s - lo);
        else if (s >= hi)
            k[i] = k_hi + d_hi * (s - hi);
        else
            k[i] = gsl_interp_eval(ip, f->roll, f->k, s, acc);
    }
    gsl_interp_accel_free(acc);
    gsl_interp_free(ip);
    for (int i = 0; i < n; i++)
        if (!(k[i] > 0.0 && isfinite(k[i])))
            return spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "mesh.model",
                                          "the finite-element stiffness table, carried to the "
                                          "end of the path, gives %g N/m at %.4f mm",
                                          k[i], (g->roll_A + i * h) * 1e3);
    return SPURDYN_OK;
}
