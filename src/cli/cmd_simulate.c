/* spurdyn simulate: steady-state dynamic response of a design. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/output.h"
#include "spurdyn/simulate.h"
#include "spurdyn/version.h"

static const char *energy_flag;

typedef struct sim_out {
    const cli_design *d;
    const spurdyn_sim_record *rec;
    const spurdyn_sim_result *r;
} sim_out;

static int stage_outputs(spurdyn_output *out, const void *ctx)
{
    const cli_design *d = ((const sim_out *)ctx)->d;
    const spurdyn_sim_record *rec = ((const sim_out *)ctx)->rec;
    const spurdyn_sim_result *r = ((const sim_out *)ctx)->r;
    int rc = EXIT_RUNTIME;
    const size_t n = rec->n;
    double *rows = malloc(sizeof(double) * n * 7);
    double *tms = malloc(sizeof(double) * n), *a1 = malloc(sizeof(double) * n);
    double *dte = malloc(sizeof(double) * n), *rate = malloc(sizeof(double) * n);
    if (!rows || !tms || !a1 || !dte || !rate)
        goto done;
    for (size_t i = 0; i < n; i++) {
        double *row = rows + 7 * i;
        row[0] = rec->t[i];
        row[1] = rec->accel1[i];
        row[2] = rec->accel2[i];
        row[3] = rec->dte[i] * 1e6;
        row[4] = rec->dte_rate[i] * 1e3;
        row[5] = rec->force[i];
        row[6] = rec->contact[i];
        tms[i] = (rec->t[i] - rec->t[0]) * 1e3;
        a1[i] = rec->accel1[i];
        dte[i] = rec->dte[i] * 1e6;
        rate[i] = rec->dte_rate[i] * 1e3;
    }
    static const char *headers[] = {"t_s",          "accel_pinion_m_s2", "accel_gear_m_s2",
                                    "dte_um",       "dte_rate_mm_s",     "force_N",
                                    "contact_pairs"};
    spurdyn_figure fp = {.name = "phase", .npanels = 1};
    fp.panel[0] = (spurdyn_plot_panel){.title = "phase portrait over one revolution",
                                       .xlabel = "DTE [um]",
                                       .ylabel = "DTE rate [mm/s]",
                                       .nseries = 1,
                                       .series = {{dte, rate, n, NULL, 0}}};
    if (spurdyn_output_csv(out, "timeseries.csv", 7, headers, rows, n))
        goto done;
    /* zoom: the first three mesh periods */
    size_t nz = (size_t)(3 * d->cfg.base.sim.steps_per_mesh) + 1;
    if (nz > n)
        nz = n;
    spurdyn_figure fa = {.name = "accel", .npanels = 2};
    fa.panel[0] = (spurdyn_plot_panel){
        .title = "pinion bearing acceleration over one pinion revolution (steady state)",
        .xlabel = "time [ms]",
        .ylabel = "acceleration [m/s^2]",
        .nseries = 1,
        .series = {{tms, a1, n, NULL}}};
    fa.panel[1] = (spurdyn_plot_panel){.title = "zoom: three mesh periods",
                                       .xlabel = "time [ms]",
                                       .ylabel = "acceleration [m/s^2]",
                                       .nseries = 1,
                                       .series = {{tms, a1, nz, NULL}}};
    spurdyn_figure fd = {.name = "dte", .npanels = 2};
    fd.panel[0] = (spurdyn_plot_panel){.title = "dynamic transmission error over one revolution",
                                       .xlabel = "time [ms]",
                                       .ylabel = "DTE [um]",
                                       .nseries = 1,
                                       .series = {{tms, dte, n, NULL}}};
    fd.panel[1] = (spurdyn_plot_panel){.title = "zoom: three mesh periods",
                                       .xlabel = "time [ms]",
                                       .ylabel = "DTE [um]",
                                       .nseries = 1,
                                       .series = {{tms, dte, nz, NULL}}};
    if (spurdyn_output_figure(out, &fa) || spurdyn_output_figure(out, &fd) ||
        spurdyn_output_figure(out, &fp))
        goto done;
    char *text = spurdyn_simulate_report_json(&d->cfg.base, r);
    if (!text)
        goto done;
    spurdyn_status st = spurdyn_output_text(out, "summary.json", text);
    free(text);
    if (st)
        goto done;
    rc = EXIT_OK;
done:
    free(rows);
    free(tms);
    free(a1);
    free(dte);
    free(rate);
    return rc != EXIT_OK;
}

static void print_text(const cli_design *d, const spurdyn_sim_result *r)
{
    const spurdyn_case *c = &d->cfg.base;
    printf("spurdyn simulate: %s  (%.6g rpm, %.6g N m, %s%s)\n\n", c->name,
           c->speed * 60 / (2 * M_PI), c->torque,
           c->sim.solver.method == SPURDYN_SOLVER_RK4 ? "RK4" : "adaptive rk8pd",
           c->mesh.extended_contact ? ", contact outside the path" : "");
    if (c->sim.solver.method == SPURDYN_SOLVER_RK4)
        printf("  steps per mesh period           %d (omega_max h = %.3g rad; check: relative "
               "error %.2g), %d reported\n",
               r->steps_per_mesh, r->step_phase, r->step_error, c->sim.steps_per_mesh);
    printf("  steady state                    %s after %d periods of %d mesh period(s) "
           "(change %.2g)\n",
           r->converged ? "converged" : "NOT converged", r->periods, r->period_meshes,
           r->relative_change);
    printf("  mesh frequency [Hz]             %.6g\n", r->mesh_frequency_hz);
    printf("  RMS pinion bearing accel [m/s^2] %.6g\n", r->rms_accel[0]);
    printf("  RMS gear bearing accel [m/s^2]   %.6g\n", r->rms_accel[1]);
    printf("  mesh harmonics of yddot_1 [m/s^2]");
    for (int k = 0; k < r->nharmonics; k++)
        printf(" %.4g", r->mesh_harmonics[k]);
    printf("\n  peak-to-peak DTE [um]           %.6g (time average %.6g)\n", r->ppdte * 1e6,
           r->mean_dte * 1e6);
    printf("  peak-to-peak pinion accel [m/s^2] %.6g\n", r->ppaccel);
    printf("  dynamic factor                  %.6g (max force %.6g N)\n", r->dynamic_factor,
           r->max_force);
    printf("  contact loss fraction           %.6g\n", r->contact_loss_fraction);
    if (c->sim.energy)
        printf("  energy over the window [J]      input %.6g, dissipated %.6g, parametric %.6g, "
               "excitation %.6g, separation %.6g\n",
               r->work[0], r->work[1], r->work[2], r->work[3], r->work[4]);
}

static int run_simulate(const cli_options *opt, spurdyn_study *study)
{
    cli_design d;
    int rc = cli_design_build(opt, study, &d);
    if (rc) {
        cli_design_free(&d);
        return rc;
    }
    if (energy_flag)
        d.cfg.base.sim.energy = true;
    spurdyn_sim_record rec = {0};
    if (opt->out_dir)
        rc = spurdyn_sim_record_alloc(&rec, spurdyn_sim_record_length(d.m.model, &d.cfg.base.sim))
                 ? EXIT_RUNTIME
                 : EXIT_OK;
    spurdyn_sim_result r;
    if (!rc) {
        d.cfg.base.sim.stop = &cli_interrupted;
        spurdyn_status st = spurdyn_simulate(d.m.model, &d.cfg.base.sim, NULL, &r,
                                             opt->out_dir ? &rec : NULL, NULL);
        if (st == SPURDYN_ERR_INTERRUPTED) {
            rc = cli_stopped(opt);
        } else if (st) {
            fprintf(stderr, "spurdyn: error: simulation failed: %s\n",
                    r.reason[0] ? r.reason : spurdyn_status_message(st));
            rc = EXIT_RUNTIME;
        } else if (!r.converged && !opt->quiet) {
            fprintf(stderr, "spurdyn: warning: %s; the numbers below are not a steady state\n",
                    r.reason);
        }
    }
    if (!rc && opt->out_dir)
        rc =
            cli_write_outputs(opt, study, stage_outputs, &(sim_out){.d = &d, .rec = &rec, .r = &r});
    if (!rc) {
        if (opt->json) {
            rc = cli_print_text(spurdyn_simulate_report_json(&d.cfg.base, &r));
        } else {
            print_text(&d, &r);
            if (opt->out_dir)
                printf("\nwrote timeseries.csv, accel.svg/png, dte.svg/png, summary.json, "
                       "study.ini, manifest.json to %s\n",
                       opt->out_dir);
        }
    }
    spurdyn_sim_record_free(&rec);
    cli_design_free(&d);
    return rc;
}

static const cli_extra_option simulate_options[] = {
    {"--energy", NULL,
     "also integrate the energy balance over the window (input, dissipated, parametric and "
     "excitation work, J)",
     &energy_flag},
    {NULL, NULL, NULL, NULL},
};

const cli_command cli_command_simulate = {
    .name = "simulate",
    .summary = "steady-state dynamic response: RMS bearing acceleration, mesh harmonics, DTE",
    .description =
        "Integrates the six-DOF nonlinear model from the static equilibrium until successive\n"
        "steady periods (a mesh period, or a revolution / the hunting period with per-tooth\n"
        "effects) agree within solver.steady_tol, then measures one window covering a pinion\n"
        "revolution. RMS values and mesh-harmonic amplitudes are continuous-time quadratures.\n"
        "JSON keys: rms_bearing_accel [m/s^2], mesh_frequency_hz, mesh_harmonics (k = 1..5,\n"
        "m/s^2), ppdte_um, dynamic_factor, contact_loss_fraction, steady_state {converged,\n"
        "periods}. --out DIR writes timeseries.csv (t_s, accel_pinion_m_s2, accel_gear_m_s2,\n"
        "dte_um, dte_rate_mm_s, force_N, contact_pairs) over one revolution, accel/dte figures\n"
        "and the phase portrait (DTE against its rate).",
    .extra = simulate_options,
    .run = run_simulate,
};
