/* spurdyn run / sweep / table: what a study's [study] kind asks, sweeps over
 * any study keys, and design tables of the optimal relief. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "common.h"
#include "journal.h"
#include "spurdyn/output.h"
#include "spurdyn/sweep.h"

/* ---- sweep and table --------------------------------------------------- */

static int stage_points(spurdyn_output *out, const void *rep)
{
    return spurdyn_output_points_report(out, rep);
}

/* Writes the report's files into --out and prints it (JSON or Markdown). */
static int points_outputs(const cli_options *opt, const spurdyn_study *study,
                          const spurdyn_points_report *rep)
{
    int rc = opt->out_dir ? cli_write_outputs(opt, study, stage_points, rep) : EXIT_OK;
    if (!rc && opt->out_dir && !rep->interrupted)
        cli_points_finish(opt->out_dir);
    if (rc || rep->interrupted)
        return rc ? rc : EXIT_INTERRUPTED; /* the outputs of the finished points are written */
    char *text = opt->json ? spurdyn_points_report_json(rep) : spurdyn_points_report_markdown(rep);
    if (opt->json && !text)
        return EXIT_RUNTIME;
    if (text && opt->json)
        puts(text);
    else if (text)
        fputs(text, stdout);
    free(text);
    return EXIT_OK;
}

static int run_points_study(const cli_options *opt, spurdyn_study *study, bool table)
{
    spurdyn_study_config cfg;
    int rc = cli_resolve(opt, study, &cfg);
    if (rc)
        return rc;
    spurdyn_diagnostic diag;
    spurdyn_diagnostic_clear(&diag);
    spurdyn_plan *plan;
    spurdyn_status st = spurdyn_plan_create(study, &plan, &diag);
    if (st)
        return cli_fail(opt, study, st, &diag);
    spurdyn_points_report rep = {.cfg = &cfg, .plan = plan, .table = table};
    if ((st = spurdyn_metric_list(study, "sweep.plot_metrics", cfg.sweep.plot_metrics, rep.metrics,
                                  SPURDYN_REPORT_MAX_METRICS, &rep.nmetrics, &diag))) {
        spurdyn_plan_destroy(plan);
        return cli_fail(opt, study, st, &diag);
    }
    spurdyn_plan_eval ctx = {
        .study = study, .plan = plan, .table = table, .stop = &cli_interrupted};
    spurdyn_point_layout_of(&cfg, !table && cfg.sweep.spectra, !table && cfg.sweep.traces,
                            &ctx.layout);
    rep.layout = &ctx.layout;
    cli_points pts = {.what = table ? "table" : "sweep",
                      .npoints = spurdyn_plan_points(plan),
                      .record_len = table ? SPURDYN_TABLE_RECORD : ctx.layout.length,
                      .eval = spurdyn_plan_eval_point,
                      .eval_group = table ? NULL : spurdyn_plan_eval_group,
                      .group = 16,
                      .ctx = &ctx,
                      .threads = cfg.sweep.threads,
                      .table = table ? &cfg : NULL};
    bool root;
    rc = cli_points_run(opt, study, opt->out_dir, &pts, &root);
    /* interrupted: the finished points are written too (the rest "not_run"),
     * and the journal stays for the resumed run */
    rep.interrupted = rc == EXIT_INTERRUPTED;
    if ((!rc || rep.interrupted) && root) {
        rep.npoints = pts.npoints;
        rep.record_len = pts.record_len;
        rep.records = pts.records;
        rep.status = pts.status;
        const long failed = spurdyn_points_failed(pts.status, pts.npoints);
        if (failed && !opt->quiet)
            fprintf(stderr, "spurdyn: warning: %ld of %ld points failed (status in the table)\n",
                    failed, pts.npoints);
        if (!opt->quiet && !rep.interrupted)
            fprintf(stderr, "spurdyn %s: %ld points, %ld from the journal, %ld computed\n",
                    pts.what, pts.npoints, pts.resumed, pts.computed);
        rc = points_outputs(opt, study, &rep);
    }
    free(pts.records);
    free(pts.status);
    spurdyn_plan_destroy(plan);
    return rc;
}

static int run_sweep(const cli_options *opt, spurdyn_study *study)
{
    return run_points_study(opt, study, false);
}

static int run_table(const cli_options *opt, spurdyn_study *study)
{
    return run_points_study(opt, study, true);
}

/* ---- run --------------------------------------------------------------- */

static int run_run(const cli_options *opt, spurdyn_study *study)
{
    char kind[32], name[80], dir[200];
    spurdyn_study_value_text(study, "study.kind", kind, sizeof kind);
    spurdyn_study_value_text(study, "study.name", name, sizeof name);
    cli_options o2 = *opt;
    if (!o2.out_dir) {
        snprintf(dir, sizeof dir, "results/%s", name);
        o2.out_dir = dir;
    }
    if (!opt->quiet && cli_mpi_rank() == 0)
        fprintf(stderr, "spurdyn run: %s study '%s' -> %s/\n", kind, name, o2.out_dir);
    const bool pointwise =
        !strcmp(kind, "sweep") || !strcmp(kind, "table") || !strcmp(kind, "tolerance");
    if (!pointwise && cli_mpi_rank() != 0)
        return EXIT_OK; /* one trajectory or one search: rank 0 alone */
    if (!strcmp(kind, "simulate"))
        return cli_command_simulate.run(&o2, study);
    if (!strcmp(kind, "optimise"))
        return cli_command_optimise.run(&o2, study);
    if (!strcmp(kind, "bifurcation"))
        return cli_command_bifurcation.run(&o2, study);
    if (!strcmp(kind, "tolerance"))
        return cli_command_tolerance.run(&o2, study);
    if (!strcmp(kind, "table"))
        return run_table(&o2, study);
    return run_sweep(&o2, study);
}

#define POINTS_HELP                                                                                \
    "Points come from [sweep]: axis1..axis4 name study keys, values1..values4 their values\n"      \
    "(lists a, b, c and ranges start:step:stop), design = factorial (every combination; the\n"     \
    "last axis varies fastest) or lhs (a Latin hypercube of `samples` points over each axis's\n"   \
    "span, seeded by sweep.seed). Points run in parallel (sweep.threads); a point's result\n"      \
    "depends only on the study and its values. With --out DIR, finished points go to the\n"        \
    "journal DIR/run.journal as they finish: a run stopped by SIGINT, SIGTERM or SIGKILL\n"        \
    "resumes from it when started again and ends with the same outputs; the journal is\n"          \
    "removed when the outputs are written. Under mpirun (built with -Dmpi=enabled) the\n"          \
    "ranks share the points.\n"

const cli_command cli_command_sweep = {
    .name = "sweep",
    .summary = "steady-state metrics over a grid or Latin hypercube of any study keys",
    .description =
        "Simulates every point of the [sweep] plan to steady state and reports, per point,\n"
        "the RMS and mesh harmonics of the pinion bearing acceleration, PPDTE, dynamic factor,\n"
        "contact loss, peak-to-peak and kurtosis (metric names: see "
        "sweep.plot_metrics).\n" POINTS_HELP
        "--out DIR writes sweep.csv, sweep.md, sweep.json, a curve per sweep.plot_metrics\n"
        "metric over axis 1 (sweep_<metric>.svg/png), a heat map over axes 1 and 2\n"
        "(heatmap_<metric>.svg/png), and with sweep.spectra / sweep.traces psd.csv and\n"
        "traces.csv with their figures.",
    .extra = NULL,
    .run = run_sweep,
};

const cli_command cli_command_table = {
    .name = "table",
    .summary = "design table: the optimal relief at each point of a sweep plan",
    .description =
        "Runs the [optimise] search at every point of the [sweep] plan (torque x speed,\n"
        "or a family of gears: gear.z1, gear.module_mm, ...) and tabulates the best\n"
        "relief with its objective beside the baseline and the classic rule.\n" POINTS_HELP
        "--out DIR writes table.md, table.csv and table.json.",
    .extra = NULL,
    .run = run_table,
};

const cli_command cli_command_run = {
    .name = "run",
    .summary = "run what the study's [study] kind asks, into results/<study name>/",
    .description =
        "kind = simulate | sweep | optimise | tolerance | table | bifurcation. The outputs go\n"
        "to results/<study.name>/ (or --out DIR), each folder with study.ini and manifest.json\n"
        "saying which command, study and version made it. Sweeps, tables and tolerance\n"
        "studies journal their finished points and resume after a kill (see `spurdyn help\n"
        "sweep`).",
    .extra = NULL,
    .run = run_run,
};
