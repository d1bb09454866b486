/* spurdyn mesh: geometry, mesh stiffness and loaded static TE of a design. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/contact.h"
#include "spurdyn/geometry.h"
#include "spurdyn/mesh.h"
#include "spurdyn/output.h"
#include "spurdyn/version.h"

#define HARRIS_POINTS 41

typedef struct mesh_run {
    cli_design d;
    spurdyn_mesh_summary sum;
    double iso_cp, iso_cga;
    int n, np; /* points per cycle, max pairs */
    double *ste, *pair_k, *scratch;
    double ppste;
    double *ste_rev; /* z1 * n, when there are per-tooth errors or eccentricity */
    double ppste_rev;
    double harris_torque[HARRIS_POINTS], harris_pp[HARRIS_POINTS];
    double single_deflection;
} mesh_run;

static void mesh_run_free(mesh_run *r)
{
    cli_design_free(&r->d);
    free(r->ste);
    free(r->pair_k);
    free(r->scratch);
    free(r->ste_rev);
}

static int compute(const cli_options *opt, const spurdyn_study *study, mesh_run *r)
{
    int rc = cli_design_build(opt, study, &r->d);
    if (rc)
        return rc;
    const spurdyn_case *c = &r->d.cfg.base;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st;
    spurdyn_mesh_table_summary(r->d.m.table, &r->sum);
    spurdyn_iso_stiffness(&r->d.m.geometry, &r->iso_cp, &r->iso_cga);
    r->n = r->d.cfg.ste_points;
    r->np = spurdyn_mesh_table_max_pairs(r->d.m.table);
    r->ste = malloc(sizeof(double) * (size_t)r->n);
    r->scratch = malloc(sizeof(double) * (size_t)r->n);
    r->pair_k = malloc(sizeof(double) * (size_t)(r->n * r->np));
    if (!r->ste || !r->pair_k || !r->scratch)
        return EXIT_RUNTIME;
    if ((st =
             spurdyn_ste_mesh_cycle(r->d.m.contact, c->torque, r->n, r->ste, r->pair_k, &r->ppste)))
        return cli_fail(opt, study, st, &d);
    const spurdyn_error_params *e = &c->errors;
    if (e->profile > 0.0 || e->eccentricity[0] > 0.0 || e->eccentricity[1] > 0.0) {
        size_t total = (size_t)r->d.m.geometry.params.teeth[0] * (size_t)r->n;
        if (!(r->ste_rev = malloc(sizeof(double) * total)))
            return EXIT_RUNTIME;
        if ((st = spurdyn_ste_revolution(r->d.m.contact, c->torque, r->n, r->ste_rev,
                                         &r->ppste_rev)))
            return cli_fail(opt, study, st, &d);
    }
    for (int i = 0; i < HARRIS_POINTS; i++) {
        r->harris_torque[i] = c->torque * 2.0 * (i + 1) / HARRIS_POINTS;
        if ((st = spurdyn_ste_mesh_cycle(r->d.m.contact, r->harris_torque[i], r->n, r->scratch,
                                         NULL, &r->harris_pp[i])))
            return cli_fail(opt, study, st, &d);
    }
    r->single_deflection = spurdyn_single_pair_deflection(r->d.m.table, c->torque);
    return EXIT_OK;
}

static json_t *pair_json(const double v[2], double scale)
{
    json_t *a = json_array();
    json_array_append_new(a, json_real(v[0] * scale));
    json_array_append_new(a, json_real(v[1] * scale));
    return a;
}

static json_t *to_json(const mesh_run *r)
{
    const spurdyn_geometry *g = &r->d.m.geometry;
    json_t *o = json_object();
    json_object_set_new(o, "command", json_string("mesh"));
    json_object_set_new(o, "spurdyn_version", json_string(SPURDYN_VERSION_STRING));
    json_object_set_new(o, "study", json_string(r->d.cfg.base.name));
    json_object_set_new(
        o, "stiffness_model",
        json_string(r->d.cfg.base.mesh.model == SPURDYN_STIFFNESS_ISO ? "iso" : "energy"));
    json_object_set_new(o, "contact_ratio", json_real(g->contact_ratio));
    json_object_set_new(o, "mean_mesh_stiffness", json_real(r->sum.mean));
    json_object_set_new(o, "min_mesh_stiffness", json_real(r->sum.min));
    json_object_set_new(o, "max_mesh_stiffness", json_real(r->sum.max));
    json_object_set_new(o, "single_pair_stiffness_mean", json_real(r->sum.single_mean));
    json_object_set_new(o, "pair_stiffness_max", json_real(r->sum.pair_max));
    json_object_set_new(o, "pair_stiffness_max_roll_mm", json_real(r->sum.pair_max_roll * 1e3));
    json_object_set_new(o, "hertz_stiffness", json_real(r->sum.hertz));
    json_object_set_new(o, "iso_c_prime_N_per_mm_um", json_real(r->iso_cp * 1e-9));
    json_object_set_new(o, "iso_c_gamma_alpha_N_per_mm_um", json_real(r->iso_cga * 1e-9));
    json_object_set_new(o, "iso_mesh_stiffness", json_real(r->iso_cga * g->params.face_width));
    json_object_set_new(o, "torque_Nm", json_real(r->d.cfg.base.torque));
    json_object_set_new(o, "normal_load_N", json_real(r->d.cfg.base.torque / g->base_radius[0]));
    json_object_set_new(o, "ppste_um", json_real(r->ppste * 1e6));
    json_object_set_new(o, "mean_ste_um", json_real(NAN));
    double mean = 0.0;
    for (int i = 0; i < r->n; i++)
        mean += r->ste[i] / r->n;
    json_object_set_new(o, "mean_ste_um", json_real(mean * 1e6));
    if (r->ste_rev)
        json_object_set_new(o, "ppste_revolution_um", json_real(r->ppste_rev * 1e6));
    json_object_set_new(o, "single_pair_deflection_um", json_real(r->single_deflection * 1e6));
    json_object_set_new(o, "relief_length_mm",
                        json_real(r->d.cfg.base.relief.type == SPURDYN_RELIEF_NONE
                                      ? 0.0
                                      : spurdyn_relief_length(&r->d.cfg.base.relief, g) * 1e3));

    json_t *geo = json_object();
    json_object_set_new(geo, "working_pressure_angle_deg",
                        json_real(g->working_pressure_angle * 180.0 / M_PI));
    json_object_set_new(geo, "centre_distance_mm", json_real(g->centre_distance * 1e3));
    json_object_set_new(geo, "reference_centre_distance_mm",
                        json_real(g->centre_distance_ref * 1e3));
    json_object_set_new(geo, "centre_distance_coef_y", json_real(g->centre_shift_coef));
    json_object_set_new(geo, "tip_shortening_coef_k", json_real(g->tip_shortening_coef));
    json_object_set_new(geo, "base_pitch_mm", json_real(g->base_pitch * 1e3));
    json_object_set_new(geo, "reference_diameter_mm", pair_json(g->ref_radius, 2e3));
    json_object_set_new(geo, "base_diameter_mm", pair_json(g->base_radius, 2e3));
    json_object_set_new(geo, "tip_diameter_mm", pair_json(g->tip_radius, 2e3));
    json_object_set_new(geo, "root_diameter_mm", pair_json(g->root_radius, 2e3));
    json_object_set_new(geo, "form_diameter_mm", pair_json(g->form_radius, 2e3));
    json_object_set_new(geo, "working_diameter_mm", pair_json(g->working_radius, 2e3));
    json_object_set_new(geo, "tip_thickness_mm", pair_json(g->tip_thickness, 1e3));
    json_object_set_new(geo, "min_shift_no_undercut", pair_json(g->min_shift, 1.0));
    json_object_set_new(geo, "path_of_contact_mm", json_real(g->path_length * 1e3));
    json_object_set_new(geo, "roll_A_mm", json_real(g->roll_A * 1e3));
    json_object_set_new(geo, "roll_lpstc_mm", json_real(g->roll_B * 1e3));
    json_object_set_new(geo, "roll_hpstc_mm", json_real(g->roll_D * 1e3));
    json_object_set_new(geo, "roll_E_mm", json_real(g->roll_E * 1e3));
    json_object_set_new(o, "geometry", geo);

    json_t *checks = json_array();
    for (int i = 0; i < SPURDYN_CHECK_COUNT; i++) {
        const spurdyn_check *k = &g->checks[i];
        json_t *c = json_object();
        json_object_set_new(c, "check", json_string(k->name));
        json_object_set_new(c, "value", json_real(k->value));
        json_object_set_new(c, "limit", json_real(k->limit));
        json_object_set_new(c, "unit", json_string(k->unit));
        json_object_set_new(c, "passed", json_boolean(k->passed));
        json_object_set_new(c, "severity", json_string(k->is_error ? "error" : "warning"));
        json_array_append_new(checks, c);
    }
    json_object_set_new(o, "checks", checks);

    spurdyn_diagnostic adv[8];
    int nadv = spurdyn_contact_advisories(r->d.m.contact, r->d.cfg.base.torque, adv, 8);
    json_t *advisories = json_array();
    for (int i = 0; i < nadv; i++) {
        spurdyn_study_name_keys(NULL, &adv[i]); /* the contact names parameters */
        json_t *a = json_object();
        json_object_set_new(a, "key", json_string(adv[i].key));
        json_object_set_new(a, "message", json_string(adv[i].message));
        json_array_append_new(advisories, a);
    }
    json_object_set_new(o, "advisories", advisories);
    json_object_set_new(
        o, "nominal_contact_stress_MPa",
        json_real(spurdyn_nominal_contact_stress(&r->d.m.geometry, r->d.cfg.base.torque) * 1e-6));

    json_t *harris = json_array();
    for (int i = 0; i < HARRIS_POINTS; i++) {
        json_t *p = json_object();
        json_object_set_new(p, "torque_Nm", json_real(r->harris_torque[i]));
        json_object_set_new(p, "ppste_um", json_real(r->harris_pp[i] * 1e6));
        json_array_append_new(harris, p);
    }
    json_object_set_new(o, "harris_map", harris);
    return o;
}

static void print_text(const mesh_run *r)
{
    const spurdyn_geometry *g = &r->d.m.geometry;
    const spurdyn_gear_params *p = &g->params;
    printf("spurdyn mesh: %s  (z %d/%d, m %g mm, alpha %g deg, b %g mm, x %g/%g)\n\n",
           r->d.cfg.base.name, p->teeth[0], p->teeth[1], p->module * 1e3,
           p->pressure_angle * 180 / M_PI, p->face_width * 1e3, p->shift[0], p->shift[1]);
    printf("geometry (ISO 21771)                    pinion      gear\n");
    printf("  reference diameter [mm]           %10.4f %10.4f\n", 2e3 * g->ref_radius[0],
           2e3 * g->ref_radius[1]);
    printf("  base diameter [mm]                %10.4f %10.4f\n", 2e3 * g->base_radius[0],
           2e3 * g->base_radius[1]);
    printf("  tip diameter [mm]                 %10.4f %10.4f\n", 2e3 * g->tip_radius[0],
           2e3 * g->tip_radius[1]);
    printf("  root diameter [mm]                %10.4f %10.4f\n", 2e3 * g->root_radius[0],
           2e3 * g->root_radius[1]);
    printf("  form diameter [mm]                %10.4f %10.4f\n", 2e3 * g->form_radius[0],
           2e3 * g->form_radius[1]);
    printf("  tip thickness [mm]                %10.4f %10.4f\n", 1e3 * g->tip_thickness[0],
           1e3 * g->tip_thickness[1]);
    printf("  shift x (undercut limit)          %4.3f (%.3f) %4.3f (%.3f)\n", p->shift[0],
           g->min_shift[0], p->shift[1], g->min_shift[1]);
    printf("  working pressure angle [deg]      %10.4f\n", g->working_pressure_angle * 180 / M_PI);
    printf("  centre distance [mm]              %10.4f  (reference %.4f)\n",
           g->centre_distance * 1e3, g->centre_distance_ref * 1e3);
    printf("  base pitch [mm]                   %10.4f\n", g->base_pitch * 1e3);
    printf("  path of contact [mm]              %10.4f\n", g->path_length * 1e3);
    printf("  contact ratio                     %10.4f\n", g->contact_ratio);
    printf("  roll A / LPSTC / HPSTC / E [mm]   %.4f / %.4f / %.4f / %.4f\n", g->roll_A * 1e3,
           g->roll_B * 1e3, g->roll_D * 1e3, g->roll_E * 1e3);
    printf("  bore radius r_int [mm]            %10.4f %10.4f\n", 1e3 * p->bore_radius[0],
           1e3 * p->bore_radius[1]);
    printf("  rim s_R / h_t (ISO 6336-3)        %10.4f %10.4f\n",
           g->checks[SPURDYN_CHECK_THIN_RIM_PINION].value,
           g->checks[SPURDYN_CHECK_THIN_RIM_GEAR].value);
    printf("  r_f / r_int (fillet foundation)   %10.4f %10.4f\n",
           g->root_radius[0] / p->bore_radius[0], g->root_radius[1] / p->bore_radius[1]);
    printf("\nmesh stiffness (%s model)\n",
           r->d.cfg.base.mesh.model == SPURDYN_STIFFNESS_ISO ? "ISO 6336-1" : "potential energy");
    printf("  mean / min / max [N/m]            %.4e / %.4e / %.4e\n", r->sum.mean, r->sum.min,
           r->sum.max);
    printf("  single pair: max [N/m] at roll    %.4e at %.4f mm\n", r->sum.pair_max,
           r->sum.pair_max_roll * 1e3);
    printf("  single pair: mean over single contact [N/m]  %.4e\n", r->sum.single_mean);
    printf("  ISO 6336-1 c' / c_gamma_alpha [N/(mm um)]    %.3f / %.3f  (c_ga b = %.4e N/m)\n",
           r->iso_cp * 1e-9, r->iso_cga * 1e-9, r->iso_cga * p->face_width);
    printf("\nloaded static transmission error at %g N m (W = %.1f N)\n", r->d.cfg.base.torque,
           r->d.cfg.base.torque / g->base_radius[0]);
    printf("  nominal contact stress [MPa]      %10.1f  (ISO 6336-2 sigma_H0)\n",
           spurdyn_nominal_contact_stress(g, r->d.cfg.base.torque) * 1e-6);
    printf("  PPSTE over a mesh cycle [um]      %10.4f\n", r->ppste * 1e6);
    if (r->ste_rev)
        printf("  PPSTE over a revolution [um]      %10.4f  (per-tooth errors, eccentricity)\n",
               r->ppste_rev * 1e6);
    printf("  single-pair deflection [um]       %10.4f  (classic relief amount)\n",
           r->single_deflection * 1e6);
    int best = 0;
    for (int i = 1; i < HARRIS_POINTS; i++)
        if (r->harris_pp[i] < r->harris_pp[best])
            best = i;
    printf("  Harris map minimum                %10.4f um at %.4g N m\n", r->harris_pp[best] * 1e6,
           r->harris_torque[best]);
}

static int stage_outputs(spurdyn_output *out, const void *ctx)
{
    const mesh_run *r = ctx;
    const spurdyn_geometry *g = &r->d.m.geometry;
    const int n = r->n, np = r->np, ncol = np + 3;
    const double rb1 = g->base_radius[0];
    int rc = EXIT_RUNTIME;
    /* mesh.csv: roll_rad, k_pair1..k_pairN, k_total, ste_um */
    double *rows = malloc(sizeof(double) * (size_t)(n + 1) * (size_t)ncol);
    const size_t npath = 513;
    double *path = malloc(sizeof(double) * npath * 2);
    double *cols = malloc(sizeof(double) * (size_t)(n + 1) * 3);
    const char **headers = malloc(sizeof(char *) * (size_t)ncol);
    char(*names)[24] = malloc(24 * (size_t)np);
    if (!rows || !path || !cols || !headers || !names)
        goto done;
    headers[0] = "roll_rad";
    for (int j = 0; j < np; j++) {
        snprintf(names[j], 24, "k_pair%d", j + 1);
        headers[1 + j] = names[j];
    }
    headers[np + 1] = "k_total";
    headers[np + 2] = "ste_um";
    for (int i = 0; i < n; i++) {
        double *row = rows + (size_t)i * (size_t)ncol, total = 0.0;
        row[0] = g->base_pitch * i / n / rb1;
        for (int j = 0; j < np; j++) {
            row[1 + j] = r->pair_k[i * np + j];
            total += row[1 + j];
        }
        row[np + 1] = total;
        row[np + 2] = r->ste[i] * 1e6;
        cols[i] = row[0];
        cols[(n + 1) + i] = total;
        cols[2 * (n + 1) + i] = row[np + 2];
    }
    for (size_t i = 0; i < npath; i++) {
        double s = g->roll_A + g->path_length * (double)i / (double)(npath - 1);
        path[2 * i] = (s - g->roll_A) / rb1;
        path[2 * i + 1] = spurdyn_mesh_table_pair(r->d.m.table, s);
    }
    static const char *pair_headers[] = {"roll_rad", "k_pair"};
    double harris[2 * HARRIS_POINTS];
    for (int i = 0; i < HARRIS_POINTS; i++) {
        harris[2 * i] = r->harris_torque[i];
        harris[2 * i + 1] = r->harris_pp[i] * 1e6;
    }
    static const char *harris_headers[] = {"torque_Nm", "ppste_um"};
    if (spurdyn_output_csv(out, "mesh.csv", ncol, headers, rows, (size_t)n) ||
        spurdyn_output_csv(out, "pair.csv", 2, pair_headers, path, npath) ||
        spurdyn_output_csv(out, "harris.csv", 2, harris_headers, harris, HARRIS_POINTS))
        goto done;

    /* Figures: pair stiffness along the path, mesh stiffness and STE over a cycle. */
    double px[513], py[513], hx[HARRIS_POINTS], hy[HARRIS_POINTS];
    for (size_t i = 0; i < npath; i++) {
        px[i] = path[2 * i] * 180.0 / M_PI;
        py[i] = path[2 * i + 1] * 1e-6;
    }
    double *cx = cols, *ck = cols + (n + 1), *cs = cols + 2 * (n + 1);
    for (int i = 0; i < n; i++) {
        cx[i] *= 180.0 / M_PI;
        ck[i] *= 1e-6;
    }
    for (int i = 0; i < HARRIS_POINTS; i++) {
        hx[i] = harris[2 * i];
        hy[i] = harris[2 * i + 1];
    }
    spurdyn_figure fig = {.name = "mesh", .npanels = 3};
    fig.panel[0] =
        (spurdyn_plot_panel){.title = "single tooth-pair stiffness along the path of contact",
                             .xlabel = "pinion roll angle from contact start [deg]",
                             .ylabel = "k_pair [N/um]",
                             .nseries = 1,
                             .series = {{px, py, npath, NULL}}};
    fig.panel[1] = (spurdyn_plot_panel){.title = "mesh stiffness over one mesh cycle",
                                        .xlabel = "pinion roll angle [deg]",
                                        .ylabel = "k_total [N/um]",
                                        .nseries = 1,
                                        .series = {{cx, ck, (size_t)n, NULL}}};
    fig.panel[2] = (spurdyn_plot_panel){.title = "loaded static transmission error",
                                        .xlabel = "pinion roll angle [deg]",
                                        .ylabel = "STE [um]",
                                        .nseries = 1,
                                        .series = {{cx, cs, (size_t)n, NULL}}};
    spurdyn_figure hfig = {.name = "harris", .npanels = 1};
    hfig.panel[0] = (spurdyn_plot_panel){.title = "Harris map: PPSTE against torque",
                                         .xlabel = "pinion torque [N m]",
                                         .ylabel = "PPSTE [um]",
                                         .nseries = 1,
                                         .series = {{hx, hy, HARRIS_POINTS, NULL}}};
    if (spurdyn_output_figure(out, &fig) || spurdyn_output_figure(out, &hfig))
        goto done;
    rc = EXIT_OK;
done:
    free(rows);
    free(path);
    free(cols);
    free(headers);
    free(names);
    return rc != EXIT_OK;
}

static int run_mesh(const cli_options *opt, spurdyn_study *study)
{
    mesh_run r;
    memset(&r, 0, sizeof r);
    int rc = compute(opt, study, &r);
    if (!rc && opt->out_dir)
        rc = cli_write_outputs(opt, study, stage_outputs, &r);
    if (!rc) {
        if (opt->json) {
            json_t *j = to_json(&r);
            char *text =
                json_dumps(j, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
            json_decref(j);
            if (text) {
                puts(text);
                free(text);
            } else {
                rc = EXIT_RUNTIME;
            }
        } else {
            print_text(&r);
            if (opt->out_dir)
                printf("\nwrote mesh.csv, pair.csv, harris.csv, mesh.svg/png, harris.svg/png, "
                       "study.ini, manifest.json to %s\n",
                       opt->out_dir);
        }
    }
    mesh_run_free(&r);
    return rc;
}

const cli_command cli_command_mesh = {
    .name = "mesh",
    .summary = "gear geometry, mesh stiffness and loaded static transmission error",
    .description =
        "Computes the pair geometry (ISO 21771) with its design checks, the tooth-pair and mesh\n"
        "stiffness (potential-energy or ISO 6336-1 model), and the loaded static transmission\n"
        "error (STE) with relief and errors at operation.torque_Nm, plus a Harris map (PPSTE\n"
        "against torque from 2/41 to 2 times the design torque).\n"
        "JSON keys: contact_ratio, mean_mesh_stiffness [N/m], ppste_um, geometry, checks, ...\n"
        "--out DIR writes mesh.csv (roll_rad, k_pair1.., k_total [N/m], ste_um over one mesh\n"
        "cycle), pair.csv (roll_rad, k_pair along the whole path), harris.csv (torque_Nm,\n"
        "ppste_um) and the figures mesh.svg/png and harris.svg/png.",
    .extra = NULL,
    .run = run_mesh,
};
