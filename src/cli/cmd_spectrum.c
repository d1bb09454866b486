/* spurdyn spectrum: Welch PSD, mesh harmonics and sidebands, indicators. */
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/output.h"
#include "spurdyn/sweep.h"

typedef struct spec_run {
    cli_design d;
    spurdyn_spectrum_analysis a;
} spec_run;

static int compute(const cli_options *opt, spurdyn_study *study, spec_run *s)
{
    int rc = cli_design_build(opt, study, &s->d);
    if (rc)
        return rc;
    s->d.cfg.base.sim.stop = &cli_interrupted;
    spurdyn_diagnostic why;
    spurdyn_diagnostic_clear(&why);
    spurdyn_status st = spurdyn_spectrum_analyse(&s->d.cfg, &s->d.m, &s->a, &why);
    if (st == SPURDYN_ERR_INTERRUPTED || cli_interrupted) /* (a signal during the analysis too) */
        return cli_stopped(opt);
    if (st == SPURDYN_ERR_NOMEM)
        return cli_fail(opt, study, st, &why);
    if (st) {
        fprintf(stderr, "spurdyn: error: simulation failed: %s\n", why.message);
        return EXIT_RUNTIME;
    }
    if (!s->a.result.converged && !opt->quiet)
        fprintf(stderr, "spurdyn: warning: %s; the spectrum is not of a steady state\n",
                s->a.result.reason);
    return EXIT_OK;
}

static int stage_outputs(spurdyn_output *out, const void *ctx)
{
    const spec_run *s = ctx;
    return spurdyn_output_spectrum_report(out, &s->d.cfg.base, &s->a) != SPURDYN_OK;
}

static void print_text(const spec_run *s)
{
    const spurdyn_spectrum_analysis *a = &s->a;
    printf("spurdyn spectrum: %s, pinion bearing acceleration over %d revolutions\n\n",
           s->d.cfg.base.name, a->revolutions);
    printf("  Welch PSD: %d segments of %zu samples (%.2f Hz), Hann, 50 %% overlap\n", a->segments,
           2 * (a->bins - 1), a->frequency_hz[1]);
    printf("  mesh frequency [Hz] %.6g; amplitudes at k f_m [m/s^2]:", a->result.mesh_frequency_hz);
    for (int k = 0; k < a->nharmonics; k++)
        printf(" %.4g", a->harmonics[k]);
    printf("\n  RMS %.4g m/s^2, peak %.4g, crest factor %.3f, kurtosis %.3f, FM4 %.3f, "
           "NA4 %.3f\n",
           a->indicators.rms, a->indicators.peak, a->indicators.crest_factor,
           a->indicators.kurtosis, a->fm4, a->na4);
}

static int run_spectrum(const cli_options *opt, spurdyn_study *study)
{
    spec_run s;
    memset(&s, 0, sizeof s);
    int rc = compute(opt, study, &s);
    if (!rc && opt->out_dir)
        rc = cli_write_outputs(opt, study, stage_outputs, &s);
    if (!rc && opt->json)
        rc = cli_print_text(spurdyn_spectrum_report_json(&s.d.cfg.base, &s.a));
    else if (!rc)
        print_text(&s);
    spurdyn_spectrum_analysis_free(&s.a);
    cli_design_free(&s.d);
    return rc;
}

const cli_command cli_command_spectrum = {
    .name = "spectrum",
    .summary = "Welch PSD, mesh harmonics and sidebands, condition indicators",
    .description =
        "Simulates to steady state, records signal.revolutions pinion revolutions of the pinion\n"
        "bearing acceleration and computes its Welch PSD (Hann, 50 % overlap, signal.segment\n"
        "samples, one-sided (m/s^2)^2/Hz), the coherent amplitudes at the mesh harmonics k f_m\n"
        "and sidebands k f_m +- j f_r from exact bins of one revolution, and RMS, peak, crest\n"
        "factor, kurtosis, FM4 (difference signal) and NA4 (residual) of the time-synchronous\n"
        "average. --out DIR writes psd.csv, psd.svg/png and spectrum.json.",
    .extra = NULL,
    .run = run_spectrum,
};
