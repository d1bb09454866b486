/* spurdyn optimise: the best relief, shift and tolerance, with and without pitting. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/optim.h"
#include "spurdyn/output.h"
#include "spurdyn/version.h"

static const char *objective_names[] = {"rms_bearing_accel", "weighted_mesh_harmonics", "ppdte_um",
                                        "dynamic_factor"};
static const char *type_names[] = {"none", "tip", "root", "tip+root"};

typedef struct row {
    const char *name;
    spurdyn_design design;
    spurdyn_eval healthy, pitted;
    long evaluations, unconverged, failed;
    char status[96];
    char reasons[320]; /* why the search's evaluations failed */
    bool present;      /* the row is reported */
    bool evaluated;    /* it has a design with its objectives (a search that found none,
                          or never started, has not) */
} row;

/* A row's objective, or NaN where it has none (never evaluated, infeasible). */
static double objective_shown(const row *r, bool pitted)
{
    const spurdyn_eval *e = pitted ? &r->pitted : &r->healthy;
    return r->evaluated && e->feasible && isfinite(e->objective) ? e->objective : (double)NAN;
}

typedef struct progress_ctx {
    bool quiet;
    double last;
    const char *unit;
} progress_ctx;

static int progress(void *ctx, const spurdyn_progress *pr)
{
    progress_ctx *p = ctx;
    if (cli_interrupted)
        return 1;
    if (p->quiet || pr->elapsed_s - p->last < 0.5)
        return 0;
    p->last = pr->elapsed_s;
    const double best = pr->best;
    static const char *stage[3] = {"healthy", "pitted", "robust"};
    char b[48];
    if (isfinite(best))
        snprintf(b, sizeof b, "best %.6g %s", best, p->unit);
    else
        snprintf(b, sizeof b, "none feasible yet");
    fprintf(stderr, "\rspurdyn optimise [%s]: %ld evaluations, %s, %.1f s   ", stage[pr->condition],
            pr->done, b, pr->elapsed_s);
    return 0;
}

/* The design as study keys: setting them (with the solver keys the
 * evaluations used) on the study and simulating gives the objective. */
static json_t *design_json(const spurdyn_design *d, const spurdyn_optim_params *p)
{
    json_t *o = json_object();
    for (int v = 0; v < SPURDYN_NVARS; v++) {
        const spurdyn_key_info *k =
            spurdyn_study_key(spurdyn_study_key_of_field(spurdyn_var_name((spurdyn_var)v)));
        char key[96];
        snprintf(key, sizeof key, "%s.%s", k->section, k->name);
        json_object_set_new(o, key, json_real(spurdyn_study_from_si(k, d->x[v])));
    }
    json_object_set_new(o, "relief.type",
                        json_string(d->x[SPURDYN_VAR_AMOUNT] > 0 ? type_names[d->type] : "none"));
    json_object_set_new(o, "relief.shape",
                        json_string(d->shape == SPURDYN_RELIEF_PARABOLIC ? "parabolic" : "linear"));
    json_object_set_new(o, "solver.steady_tol", json_real(p->steady_tol));
    json_object_set_new(o, "solver.max_mesh_periods", json_integer(p->max_mesh_periods));
    return o;
}

static json_t *number_or_null(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *row_json(const row *r, const spurdyn_optim_params *p)
{
    json_t *o = json_object();
    if (r->evaluated)
        json_object_set_new(o, "design", design_json(&r->design, p));
    else
        json_object_set_new(o, "design", json_null());
    /* null where a design is infeasible, failed, or was never found */
    json_object_set_new(o, "objective", number_or_null(objective_shown(r, false)));
    json_object_set_new(o, "objective_pitted", number_or_null(objective_shown(r, true)));
    if (r->evaluated && (!r->healthy.feasible || !isfinite(r->healthy.objective)))
        json_object_set_new(o, "reason", json_string(r->healthy.reason));
    if (r->reasons[0])
        json_object_set_new(o, "failures", json_string(r->reasons));
    json_object_set_new(o, "evaluations", json_integer(r->evaluations));
    json_object_set_new(o, "unconverged_evaluations", json_integer(r->unconverged));
    json_object_set_new(o, "failed_evaluations", json_integer(r->failed));
    json_object_set_new(o, "feasible", json_boolean(r->evaluated && r->healthy.feasible));
    json_object_set_new(o, "converged",
                        json_boolean(r->evaluated && r->healthy.converged && r->pitted.converged));
    json_object_set_new(o, "status", json_string(r->status));
    return o;
}

static void evaluate_both(spurdyn_optimizer *o, row *r)
{
    spurdyn_optimizer_evaluate(o, &r->design, false, &r->healthy);
    spurdyn_optimizer_evaluate(o, &r->design, true, &r->pitted);
    r->present = r->evaluated = true;
}

/* A search row's value in its own condition: healthy, pitted, or the worse
 * of the two (robust); +inf where it has none. */
static double condition_value(const row *r, int cond)
{
    const double h = objective_shown(r, false), p = objective_shown(r, true);
    const double v = cond == 0 ? h : cond == 1 ? p : fmax(h, p);
    return isfinite(v) ? v : HUGE_VAL;
}

/* Each search row reports the best design any search found for its
 * condition: a search can end in a local optimum that another condition's
 * search beat in this one (every row's design is evaluated in both
 * conditions, so no evaluation is added); the row then says so. */
static void cross_check(row *rows, int n)
{
    row found[3];
    memcpy(found, rows, sizeof(row) * (size_t)n);
    static const char *names[3] = {"healthy", "pitted", "robust"};
    for (int c = 0; c < n; c++) {
        int best = c;
        for (int q = 0; q < n; q++)
            if (condition_value(&found[q], c) < condition_value(&found[best], c))
                best = q;
        if (best == c)
            continue;
        row *r = &rows[c];
        r->design = found[best].design;
        r->healthy = found[best].healthy;
        r->pitted = found[best].pitted;
        r->evaluated = true;
        char st[sizeof r->status];
        snprintf(st, sizeof st, "the %s search's design, better here; own: %.40s", names[best],
                 r->status);
        memcpy(r->status, st, sizeof st);
    }
}

/* A table cell: the number (%.5g), or a dash where there is none. */
static const char *cell(char *buf, size_t n, double v)
{
    if (isfinite(v))
        snprintf(buf, n, "%.5g", v);
    else
        snprintf(buf, n, "-");
    return buf;
}

/* The rows of a run: the references evaluated, then the searches. */
typedef struct optimise_run {
    const spurdyn_optim_params *p;
    const char *name;
    row rows[5];
    int conds;
    bool none_feasible;
    long nh; /* evaluations in the history */
    const double *hist_obj, *hist_best;
} optimise_run;

/* The searches of every condition, each into its row; SPURDYN_OK or the
 * run's failure (out of memory). */
static spurdyn_status search(const cli_options *opt, spurdyn_optimizer *o, optimise_run *R)
{
    const char *names[5] = {"baseline", "classic", "healthy", "pitted", "robust"};
    row *rows = R->rows;
    memset(rows, 0, sizeof R->rows);
    for (int i = 0; i < 5; i++)
        rows[i].name = names[i];
    spurdyn_design base;
    spurdyn_optimizer_base_design(o, &base);
    spurdyn_optimizer_references(o, &rows[0].design, &rows[1].design);
    snprintf(rows[0].status, sizeof rows[0].status, "reference: the gear as given, no relief");
    snprintf(rows[1].status, sizeof rows[1].status,
             "reference: the gear as given, long linear tip relief = single-pair deflection at "
             "design load");
    evaluate_both(o, &rows[0]);
    evaluate_both(o, &rows[1]);
    R->conds = R->p->pitted ? 3 : 1;
    spurdyn_optim_result res[3];
    spurdyn_status cst[3];
    spurdyn_status st = spurdyn_optimizer_run_many(o, R->conds, (const int[]){0, 1, 2}, res, cst);
    if (st)
        return st;
    for (int c = 0; c < R->conds; c++) {
        row *r = &rows[2 + c];
        snprintf(r->status, sizeof r->status, "%s", res[c].status);
        snprintf(r->reasons, sizeof r->reasons, "%s", res[c].reasons);
        r->evaluations = res[c].evaluations;
        r->unconverged = res[c].unconverged;
        r->failed = res[c].failed;
        if (cst[c]) { /* no feasible design: the row is reported, with no numbers */
            r->present = true;
            r->design = base;
            R->none_feasible = R->none_feasible || !cli_interrupted;
            if (!cli_interrupted) /* why the exit status is 3: said even when quiet */
                fprintf(stderr, "%sspurdyn optimise: no feasible design in the %s search: %s\n",
                        opt->quiet ? "" : "\n", r->name, r->reasons[0] ? r->reasons : r->status);
            continue;
        }
        r->design = res[c].design;
        evaluate_both(o, r);
    }
    cross_check(rows + 2, R->conds);
    R->nh = spurdyn_optimizer_history(o, &R->hist_obj, &R->hist_best);
    return SPURDYN_OK;
}

static json_t *optimise_json(const optimise_run *R)
{
    const spurdyn_optim_params *p = R->p;
    json_t *j = json_object();
    json_object_set_new(j, "command", json_string("optimise"));
    json_object_set_new(j, "spurdyn_version", json_string(SPURDYN_VERSION_STRING));
    json_object_set_new(j, "study", json_string(R->name));
    json_object_set_new(j, "objective_name", json_string(objective_names[p->objective]));
    json_object_set_new(j, "objective_unit", json_string(spurdyn_objective_unit(p->objective)));
    json_object_set_new(
        j, "form", json_string(p->form == SPURDYN_FORM_MINIMISE ? "minimise" : "max_tolerance"));
    for (int i = 0; i < 5; i++)
        if (R->rows[i].present)
            json_object_set_new(j, R->rows[i].name, row_json(&R->rows[i], p));
    json_object_set_new(j, "outcome",
                        json_string(cli_interrupted    ? "interrupted"
                                    : R->none_feasible ? "no feasible design"
                                                       : "optimised"));
    json_object_set_new(j, "total_evaluations", json_integer(R->nh));
    if (cli_interrupted)
        json_object_set_new(j, "interrupted", json_true());
    return j;
}

/* results.md into md (size n) and the designs' rows (5 x 8) into csv;
 * returns the length written and the rows in *nrow. */
static size_t results_md(const optimise_run *R, char *md, size_t n, double *csv, int *nrow)
{
    const spurdyn_optim_params *p = R->p;
    const char *unit = spurdyn_objective_unit(p->objective);
    size_t u = (size_t)snprintf(
        md, n,
        "# spurdyn optimise: %s\n\nObjective: %s [%s]; %s. Each design evaluated "
        "healthy and with the study's pit.\n\n"
        "| design | x1 | x2 | relief | amount [um] | length [mm] | tolerance [um] | "
        "healthy [%s] | pitted [%s] | evaluations |\n|---|---|---|---|---|---|---|---|---|"
        "---|\n",
        R->name, objective_names[p->objective], unit,
        p->form == SPURDYN_FORM_MINIMISE ? "minimised" : "largest tolerance under target", unit,
        unit);
    *nrow = 0;
    for (int i = 0; i < 5 && u < n; i++) {
        const row *r = &R->rows[i];
        if (!r->present)
            continue;
        const double *x = r->design.x;
        const double x2 = x[SPURDYN_VAR_X2];
        char oh[32], op[32];
        if (r->evaluated)
            u += (size_t)snprintf(
                md + u, n - u,
                "| %s | %.4f | %.4f | %s %s | %.3f | %.3f | %.3f | %s | %s | %ld |\n", r->name,
                x[SPURDYN_VAR_X1], x2,
                x[SPURDYN_VAR_AMOUNT] > 0 ? type_names[r->design.type] : "none",
                r->design.shape == SPURDYN_RELIEF_PARABOLIC ? "parabolic" : "linear",
                x[SPURDYN_VAR_AMOUNT] * 1e6, x[SPURDYN_VAR_LENGTH] * 1e3,
                x[SPURDYN_VAR_TOLERANCE] * 1e6, cell(oh, sizeof oh, objective_shown(r, false)),
                cell(op, sizeof op, objective_shown(r, true)), r->evaluations);
        else
            u += (size_t)snprintf(
                md + u, n - u, "| %s | %s | - | - | - | - | - | - | - | %ld |\n", r->name,
                cli_interrupted ? "interrupted before a feasible design" : "no feasible design",
                r->evaluations);
        double *c = csv + 8 * (*nrow)++;
        const double nan = (double)NAN;
        c[0] = i;
        c[1] = r->evaluated ? x[SPURDYN_VAR_X1] : nan;
        c[2] = r->evaluated ? x2 : nan;
        c[3] = r->evaluated ? x[SPURDYN_VAR_AMOUNT] * 1e6 : nan;
        c[4] = r->evaluated ? x[SPURDYN_VAR_LENGTH] * 1e3 : nan;
        c[5] = r->evaluated ? x[SPURDYN_VAR_TOLERANCE] * 1e6 : nan;
        c[6] = objective_shown(r, false);
        c[7] = objective_shown(r, true);
    }
    if (u < n)
        u += (size_t)snprintf(
            md + u, n - u,
            "\nRows: 0 baseline (the gear as given, no relief), 1 classic rule (the gear "
            "as given, long linear tip relief = single-pair deflection at design load), 2 "
            "best healthy, 3 best pitted, 4 robust (minimises the worse of the two). A "
            "dash: no feasible design (infeasible, failed or never evaluated).\n");
    for (int i = 2; i < 5 && u < n; i++)
        if (R->rows[i].present && R->rows[i].reasons[0])
            u += (size_t)snprintf(md + u, n - u, "\n%s search: %s.\n", R->rows[i].name,
                                  R->rows[i].reasons);
    return u;
}

/* results.md, designs.csv, history.csv, the convergence figure and
 * optimise.json. */
typedef struct optimise_out {
    const optimise_run *run;
    const json_t *report;
} optimise_out;

static int stage_outputs(spurdyn_output *out, const void *ctx)
{
    const optimise_run *R = ((const optimise_out *)ctx)->run;
    const json_t *j = ((const optimise_out *)ctx)->report;
    const long nh = R->nh;
    char md[8192];
    double csv[5 * 8];
    int nrow;
    const size_t u = results_md(R, md, sizeof md, csv, &nrow);
    static const char *ch[] = {"row",
                               "x1",
                               "x2",
                               "relief_amount_um",
                               "relief_length_mm",
                               "tolerance_um",
                               "objective_healthy",
                               "objective_pitted"};
    double *hist = malloc(sizeof(double) * (size_t)(nh > 0 ? nh : 1) * 3);
    double *hx = malloc(sizeof(double) * (size_t)(nh > 0 ? nh : 1));
    for (long i = 0; hist && hx && i < nh; i++) {
        hist[3 * i] = (double)(i + 1);
        hist[3 * i + 1] = R->hist_obj[i];
        hist[3 * i + 2] = R->hist_best[i];
        hx[i] = (double)(i + 1);
    }
    static const char *hh[] = {"evaluation", "objective", "best_so_far"};
    spurdyn_figure f = {.name = "convergence", .npanels = 1};
    f.panel[0] = (spurdyn_plot_panel){
        .title = "optimisation history (healthy, pitted, robust searches in turn)",
        .xlabel = "evaluation",
        .ylabel = objective_names[R->p->objective],
        .nseries = 2,
        .series = {{hx, R->hist_obj, (size_t)nh, "objective", 1},
                   {hx, R->hist_best, (size_t)nh, "best so far", 0}}};
    char *text = json_dumps(j, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    int bad = !hist || !hx || !text || u >= sizeof md ||
              spurdyn_output_text(out, "results.md", md) ||
              spurdyn_output_csv(out, "designs.csv", 8, ch, csv, (size_t)nrow) ||
              spurdyn_output_csv(out, "history.csv", 3, hh, hist, (size_t)nh) ||
              (nh > 0 && spurdyn_output_figure(out, &f)) ||
              spurdyn_output_text(out, "optimise.json", text);
    free(text);
    free(hist);
    free(hx);
    return bad;
}

static void print_text(const optimise_run *R)
{
    const spurdyn_optim_params *p = R->p;
    printf("spurdyn optimise: %s, objective %s [%s]\n\n", R->name, objective_names[p->objective],
           spurdyn_objective_unit(p->objective));
    printf("  %-9s %8s %8s %-16s %10s %10s %10s %12s %12s\n", "design", "x1", "x2", "relief",
           "amount um", "length mm", "tol. um", "healthy", "pitted");
    for (int i = 0; i < 5; i++) {
        const row *r = &R->rows[i];
        if (!r->present)
            continue;
        if (!r->evaluated) {
            printf("  %-9s %s\n", r->name,
                   cli_interrupted ? "interrupted before a feasible design" : "no feasible design");
            continue;
        }
        char rel[32], oh[32], op[32];
        snprintf(rel, sizeof rel, "%s %s",
                 r->design.x[SPURDYN_VAR_AMOUNT] > 0 ? type_names[r->design.type] : "none",
                 r->design.shape == SPURDYN_RELIEF_PARABOLIC ? "parab." : "linear");
        printf("  %-9s %8.4f %8.4f %-16s %10.3f %10.3f %10.3f %12s %12s\n", r->name,
               r->design.x[SPURDYN_VAR_X1], r->design.x[SPURDYN_VAR_X2], rel,
               r->design.x[SPURDYN_VAR_AMOUNT] * 1e6, r->design.x[SPURDYN_VAR_LENGTH] * 1e3,
               r->design.x[SPURDYN_VAR_TOLERANCE] * 1e6,
               cell(oh, sizeof oh, objective_shown(r, false)),
               cell(op, sizeof op, objective_shown(r, true)));
    }
    printf("\n  %ld evaluations in all\n", R->nh);
}

static int run_optimise(const cli_options *opt, spurdyn_study *study)
{
    cli_design d;
    int rc = cli_design_build(opt, study, &d);
    if (rc) {
        cli_design_free(&d);
        return rc;
    }
    optimise_run R = {.p = &d.cfg.optim, .name = d.cfg.base.name};
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_optimizer *o;
    spurdyn_status st = spurdyn_optimizer_create(&d.cfg.base, R.p, &o, &diag);
    if (st) {
        rc = cli_fail(opt, study, st, &diag);
        cli_design_free(&d);
        return rc;
    }
    progress_ctx pc = {
        .quiet = opt->quiet, .unit = spurdyn_objective_unit(R.p->objective), .last = -1};
    spurdyn_optimizer_set_progress(o, progress, &pc);
    if ((st = search(opt, o, &R))) { /* out of memory: nothing to report */
        rc = cli_fail(opt, study, st, &diag);
        spurdyn_optimizer_destroy(o);
        cli_design_free(&d);
        return rc;
    }
    if (!opt->quiet)
        fprintf(stderr, "\n");
    json_t *j = optimise_json(&R);
    if (opt->out_dir)
        rc = cli_write_outputs(opt, study, stage_outputs, &(optimise_out){.run = &R, .report = j});
    if (!rc && cli_interrupted)
        fprintf(stderr,
                "spurdyn: interrupted by %s: the searches stopped with their best so far%s%s\n",
                cli_signal_name(), opt->out_dir ? ", written to " : "",
                opt->out_dir ? opt->out_dir : "");
    if (!rc && opt->json) {
        rc = cli_print_json(j);
        j = NULL;
    } else if (!rc) {
        print_text(&R);
    }
    json_decref(j);
    spurdyn_optimizer_destroy(o);
    cli_design_free(&d);
    if (rc == EXIT_OK && cli_interrupted)
        return EXIT_INTERRUPTED;
    return rc == EXIT_OK && R.none_feasible ? EXIT_NO_FEASIBLE : rc;
}

const cli_command cli_command_optimise = {
    .name = "optimise",
    .summary = "best relief, shift and tolerance, with and without pitting (NLopt, Ipopt)",
    .description =
        "Searches the free variables of [optimise] (vary_x1, vary_x2, vary_amount, vary_length,\n"
        "vary_tolerance, with their bounds) for each relief type and shape listed, with an\n"
        "NLopt global algorithm and a local polish, or Ipopt for form = max_tolerance; for the\n"
        "healthy gear, with the [defect] pit, and for the worse of the two. Reports these beside\n"
        "the baseline (the gear as given, no relief) and the classic rule on that gear, each\n"
        "evaluated in both conditions. JSON keys: baseline, classic, healthy, pitted, robust,\n"
        "each with design (study keys and values: --set them on the study and simulate gives\n"
        "objective), objective, objective_pitted (null where none is feasible), evaluations,\n"
        "status, failures; objective_name and outcome. --out DIR writes results.md,\n"
        "designs.csv, history.csv and convergence.svg/png. Exit status 3: no feasible design\n"
        "(the reasons, counted, on stderr and in results.md).",
    .extra = NULL,
    .run = run_optimise,
};
