/* Plans of many runs: the points of a sweep or design table. */
#include "spurdyn/sweep.h"

#include <ctype.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define VALUE_MAX SPURDYN_VALUE_MAX /* characters of one point value */

typedef struct plan_axis {
    char key[64];
    int n; /* values (factorial) */
    char (*v)[VALUE_MAX];
    double lo, hi; /* span (lhs) */
    bool integer;
} plan_axis;

struct spurdyn_plan {
    int naxes;
    plan_axis ax[SPURDYN_PLAN_MAX_AXES];
    bool factorial;
    bool hold;    /* gear.x2 follows the gear.x1 axis: x2 = x_sum - x1 */
    double x_sum; /* x1 + x2 of the study */
    long npoints;
    char (*lhs)[VALUE_MAX]; /* npoints x naxes (lhs) */
};

/* ---- plan -------------------------------------------------------------- */

static spurdyn_status plan_error(const spurdyn_study *s, spurdyn_diagnostic *diag,
                                 spurdyn_status st, int axis_no, bool values, const char *fmt, ...)
{
    char key[32], msg[sizeof diag->message];
    snprintf(key, sizeof key, "sweep.%s%d", values ? "values" : "axis", axis_no);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return spurdyn_study_error(s, diag, st, key, "%s", msg);
}

/* Expands one axis's list into values (factorial) or its span (lhs). */
static spurdyn_status parse_axis(const spurdyn_study *s, int no, const char *list, bool lhs,
                                 plan_axis *a, spurdyn_diagnostic *diag)
{
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_value_list l;
    spurdyn_status st = spurdyn_value_list_expand(list, lhs, SPURDYN_PLAN_MAX_POINTS, &l, &d);
    if (st)
        return st == SPURDYN_ERR_NOMEM ? st : plan_error(s, diag, st, no, true, "%s", d.message);
    a->n = l.n;
    a->v = l.v;
    a->lo = l.lo;
    a->hi = l.hi;
    return SPURDYN_OK;
}

/* Sets one value on a scratch copy to check it against the key's range. */
static spurdyn_status check_value(const spurdyn_study *s, spurdyn_study *scratch, int no,
                                  const char *key, const char *value, spurdyn_diagnostic *diag)
{
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_set(scratch, key, value, 0, &d);
    if (st)
        return plan_error(s, diag, st, no, true, "%s = %s: %s", key, value, d.message);
    return SPURDYN_OK;
}

static void format_sample(double x, bool integer, char *out)
{
    if (integer)
        snprintf(out, VALUE_MAX, "%.0f", round(x));
    else
        snprintf(out, VALUE_MAX, "%.6g", x);
}

spurdyn_status spurdyn_plan_create(const spurdyn_study *s, spurdyn_plan **out,
                                   spurdyn_diagnostic *diag)
{
    if (!s || !out)
        return SPURDYN_ERR_INVALID_ARG;
    *out = NULL;
    spurdyn_plan *p = calloc(1, sizeof *p);
    spurdyn_study *scratch = NULL;
    if (!p || spurdyn_study_copy(s, &scratch)) {
        free(p);
        return SPURDYN_ERR_NOMEM;
    }
    char buf[256];
    spurdyn_study_value_text(s, "sweep.design", buf, sizeof buf);
    p->factorial = strcmp(buf, "lhs") != 0;
    spurdyn_study_value_text(s, "mesh.model", buf, sizeof buf);
    const bool fe = !strcmp(buf, "fe");
    spurdyn_status st = SPURDYN_OK;
    bool ended = false;
    for (int i = 0; i < SPURDYN_PLAN_MAX_AXES && !st; i++) {
        char kname[32], vname[32], key[64], list[256];
        snprintf(kname, sizeof kname, "sweep.axis%d", i + 1);
        snprintf(vname, sizeof vname, "sweep.values%d", i + 1);
        spurdyn_study_value_text(s, kname, key, sizeof key);
        spurdyn_study_value_text(s, vname, list, sizeof list);
        bool has_key = strcmp(key, "none") != 0, has_list = strcmp(list, "none") != 0;
        if (!has_key && !has_list) {
            ended = true;
            continue;
        }
        if (!has_key || !has_list) {
            st = plan_error(s, diag, SPURDYN_ERR_PARSE, i + 1, !has_key,
                            has_key ? "axis %d names %s but has no values"
                                    : "values are given but sweep.axis%d is none",
                            i + 1, key);
            break;
        }
        if (ended) {
            st = plan_error(s, diag, SPURDYN_ERR_PARSE, i + 1, false,
                            "axis %d follows an axis that is none; number the axes from 1", i + 1);
            break;
        }
        int k = spurdyn_study_key_find(key);
        const spurdyn_key_info *ki = k >= 0 ? spurdyn_study_key(k) : NULL;
        if (!ki) {
            char advice[200];
            spurdyn_study_key_advice(key, advice, sizeof advice);
            st = plan_error(s, diag, SPURDYN_ERR_UNKNOWN_KEY, i + 1, false,
                            "'%s' is not a study key: %s", key,
                            *advice ? advice : "see `spurdyn simulate --dump-study`");
            break;
        }
        if (!strcmp(ki->section, "study") || !strcmp(ki->section, "sweep")) {
            st = plan_error(s, diag, SPURDYN_ERR_RANGE, i + 1, false,
                            "%s cannot be swept (keys of [study] and [sweep] define the run)", key);
            break;
        }
        if (fe && !strcmp(ki->section, "gear") && strcmp(key, "gear.density_kg_m3") &&
            strcmp(key, "gear.min_tip_thickness_coef")) {
            st = plan_error(s, diag, SPURDYN_ERR_UNSUPPORTED, i + 1, false,
                            "%s changes the tooth bodies, and mesh.model = fe holds one "
                            "geometry's finite-element stiffness: sweep it with the energy model",
                            key);
            break;
        }
        for (int j = 0; j < p->naxes; j++)
            if (!strcmp(p->ax[j].key, key)) {
                st = plan_error(s, diag, SPURDYN_ERR_RANGE, i + 1, false, "%s is already axis %d",
                                key, j + 1);
                break;
            }
        if (st)
            break;
        plan_axis *a = &p->ax[p->naxes];
        snprintf(a->key, sizeof a->key, "%s", key);
        a->integer = ki->kind == SPURDYN_KEY_INT;
        bool numeric = ki->kind == SPURDYN_KEY_INT || ki->kind == SPURDYN_KEY_REAL ||
                       ki->kind == SPURDYN_KEY_REAL_OR_CHOICE;
        if (!p->factorial && !numeric) {
            st = plan_error(s, diag, SPURDYN_ERR_RANGE, i + 1, false,
                            "%s is not numeric; a Latin hypercube varies numbers (use design = "
                            "factorial)",
                            key);
            break;
        }
        if ((st = parse_axis(s, i + 1, list, !p->factorial, a, diag)))
            break;
        for (int j = 0; j < a->n && !st; j++)
            st = check_value(s, scratch, i + 1, key, a->v[j], diag);
        if (!p->factorial && !st) {
            char lo[VALUE_MAX], hi[VALUE_MAX];
            format_sample(a->lo, a->integer, lo);
            format_sample(a->hi, a->integer, hi);
            if (!(st = check_value(s, scratch, i + 1, key, lo, diag)))
                st = check_value(s, scratch, i + 1, key, hi, diag);
        }
        p->naxes++;
    }
    if (!st && p->naxes == 0)
        st = plan_error(s, diag, SPURDYN_ERR_PARSE, 1, false,
                        "a sweep needs at least one axis: sweep.axis1 = section.key and "
                        "sweep.values1 = a list or start:step:stop");
    p->hold = spurdyn_study_value(s, "sweep.hold_centre_distance") > 0;
    if (!st && p->hold) {
        bool x1 = false, x2 = false;
        for (int a = 0; a < p->naxes; a++) {
            x1 = x1 || !strcmp(p->ax[a].key, "gear.x1");
            x2 = x2 || !strcmp(p->ax[a].key, "gear.x2");
        }
        if (!x1 || x2) {
            st = spurdyn_diagnostic_set(diag, SPURDYN_ERR_RANGE, "sweep.hold_centre_distance",
                                        "holding the centre distance needs a gear.x1 axis and no "
                                        "gear.x2 axis (x2 follows x1)");
            if (diag)
                diag->line = spurdyn_study_key_line(s, "sweep.hold_centre_distance");
        }
        p->x_sum = spurdyn_study_value(s, "gear.x1") + spurdyn_study_value(s, "gear.x2");
    }
    if (!st && p->factorial) {
        double n = 1;
        for (int i = 0; i < p->naxes; i++)
            n *= p->ax[i].n;
        if (n > SPURDYN_PLAN_MAX_POINTS)
            st = plan_error(s, diag, SPURDYN_ERR_RANGE, 1, true,
                            "the axes make %.0f points, more than %d", n, SPURDYN_PLAN_MAX_POINTS);
        p->npoints = (long)n;
    } else if (!st) {
        /* Latin hypercube: each axis's span cut into N strata, one sample per
         * stratum at a uniform offset, strata permuted independently per axis */
        p->npoints = (long)spurdyn_study_value(s, "sweep.samples");
        p->lhs = malloc(sizeof *p->lhs * (size_t)p->npoints * (size_t)p->naxes);
        size_t *perm = malloc(sizeof(size_t) * (size_t)p->npoints);
        gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
        if (!p->lhs || !perm || !r) {
            st = SPURDYN_ERR_NOMEM;
        } else {
            gsl_rng_set(r, (unsigned long)spurdyn_study_value(s, "sweep.seed"));
            for (int a = 0; a < p->naxes; a++) {
                for (long j = 0; j < p->npoints; j++)
                    perm[j] = (size_t)j;
                gsl_ran_shuffle(r, perm, (size_t)p->npoints, sizeof(size_t));
                const plan_axis *ax = &p->ax[a];
                for (long j = 0; j < p->npoints; j++) {
                    double u = ((double)perm[j] + gsl_rng_uniform(r)) / (double)p->npoints;
                    format_sample(ax->lo + u * (ax->hi - ax->lo), ax->integer,
                                  p->lhs[(size_t)j * (size_t)p->naxes + (size_t)a]);
                }
            }
        }
        free(perm);
        gsl_rng_free(r);
    }
    spurdyn_study_destroy(scratch);
    if (st) {
        spurdyn_plan_destroy(p);
        return st;
    }
    *out = p;
    return SPURDYN_OK;
}

void spurdyn_plan_destroy(spurdyn_plan *p)
{
    if (!p)
        return;
    for (int i = 0; i < SPURDYN_PLAN_MAX_AXES; i++)
        free(p->ax[i].v);
    free(p->lhs);
    free(p);
}

int spurdyn_plan_axes(const spurdyn_plan *p)
{
    return p->naxes;
}

const char *spurdyn_plan_axis_key(const spurdyn_plan *p, int axis)
{
    return axis >= 0 && axis < p->naxes ? p->ax[axis].key : NULL;
}

int spurdyn_plan_axis_length(const spurdyn_plan *p, int axis)
{
    if (axis < 0 || axis >= p->naxes)
        return 0;
    return p->factorial ? p->ax[axis].n : (int)p->npoints;
}

bool spurdyn_plan_is_factorial(const spurdyn_plan *p)
{
    return p->factorial;
}

long spurdyn_plan_points(const spurdyn_plan *p)
{
    return p->npoints;
}

const char *spurdyn_plan_value(const spurdyn_plan *p, long point, int axis)
{
    if (point < 0 || point >= p->npoints || axis < 0 || axis >= p->naxes)
        return NULL;
    if (!p->factorial)
        return p->lhs[(size_t)point * (size_t)p->naxes + (size_t)axis];
    long stride = 1;
    for (int a = p->naxes - 1; a > axis; a--)
        stride *= p->ax[a].n;
    return p->ax[axis].v[(point / stride) % p->ax[axis].n];
}

double spurdyn_plan_number(const spurdyn_plan *p, long point, int axis)
{
    const char *t = spurdyn_plan_value(p, point, axis);
    double x;
    int n;
    return t && !spurdyn_list_numbers(t, &x, 1, &n, NULL) && n == 1 ? x : (double)NAN;
}

spurdyn_status spurdyn_plan_apply(const spurdyn_plan *p, long point, spurdyn_study *s,
                                  spurdyn_diagnostic *diag)
{
    if (!p || !s || point < 0 || point >= p->npoints)
        return SPURDYN_ERR_INVALID_ARG;
    for (int a = 0; a < p->naxes; a++) {
        spurdyn_status st =
            spurdyn_study_set(s, p->ax[a].key, spurdyn_plan_value(p, point, a), 0, diag);
        if (st)
            return st;
    }
    if (p->hold) {
        char x2[40];
        snprintf(x2, sizeof x2, "%.17g", p->x_sum - spurdyn_study_value(s, "gear.x1"));
        return spurdyn_study_set(s, "gear.x2", x2, 0, diag);
    }
    return SPURDYN_OK;
}
