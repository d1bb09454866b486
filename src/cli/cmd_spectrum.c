/* spurdyn spectrum: Welch PSD, mesh harmonics and sidebands, indicators. */
#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/output.h"
#include "spurdyn/signal.h"
#include "spurdyn/version.h"

typedef struct spec_run {
    cli_design d;
    spurdyn_sim_result r;
    spurdyn_sim_record rec;
    size_t n, per_rev, nb;
    double fs;
    double *psd, *freq;
    int nseg;
    int nh, ns; /* harmonics, sidebands per side */
    double harm[SPURDYN_MAX_HARMONICS];
    double *side_amp; /* nh x 2 ns: k f_m - ns .. -1, +1 .. +ns */
    spurdyn_indicators ind;
    double fm4, na4;
} spec_run;

static int compute(const cli_options *opt, spurdyn_study *study, spec_run *s)
{
    int rc = cli_design_build(opt, study, &s->d);
    if (rc)
        return rc;
    const spurdyn_case *c = &s->d.cfg.base;
    spurdyn_sim_settings sim = c->sim;
    sim.window_revolutions = s->d.cfg.signal_revolutions;
    if (spurdyn_sim_record_alloc(&s->rec, spurdyn_sim_record_length(s->d.m.model, &sim)))
        return EXIT_RUNTIME;
    sim.stop = &cli_interrupted;
    spurdyn_status st = spurdyn_simulate(s->d.m.model, &sim, NULL, &s->r, &s->rec, NULL);
    if (st == SPURDYN_ERR_INTERRUPTED)
        return cli_stopped(opt);
    if (st) {
        fprintf(stderr, "spurdyn: error: simulation failed: %s\n", s->r.reason);
        return EXIT_RUNTIME;
    }
    if (!s->r.converged && !opt->quiet)
        fprintf(stderr, "spurdyn: warning: %s; the spectrum is not of a steady state\n",
                s->r.reason);
    const int z1 = s->d.m.geometry.params.teeth[0];
    s->per_rev = (size_t)z1 * (size_t)sim.steps_per_mesh;
    s->n = s->per_rev * (size_t)sim.window_revolutions; /* drop the closing sample */
    s->fs = sim.steps_per_mesh * s->r.mesh_frequency_hz;
    size_t L = (size_t)s->d.cfg.signal_segment;
    if (L > s->n)
        L = s->n;
    s->nb = L / 2 + 1;
    s->psd = malloc(sizeof(double) * s->nb);
    s->freq = malloc(sizeof(double) * s->nb);
    s->nh = sim.nharmonics;
    s->ns = s->d.cfg.signal_sidebands;
    s->side_amp = malloc(sizeof(double) * (size_t)(s->nh * (2 * s->ns + 1) + 1));
    double *tsa = malloc(sizeof(double) * s->per_rev), *res = malloc(sizeof(double) * s->per_rev);
    spurdyn_spectrum *welch = NULL, *rev = NULL;
    int *bins = malloc(sizeof(int) * (size_t)(s->nh * (2 * s->ns + 1) + 1));
    if (!s->psd || !s->freq || !s->side_amp || !tsa || !res || !bins ||
        spurdyn_spectrum_create(L, &welch) || spurdyn_spectrum_create(s->per_rev, &rev)) {
        rc = EXIT_RUNTIME;
        goto done;
    }
    spurdyn_welch_settings ws;
    spurdyn_welch_settings_defaults(&ws);
    ws.segment = L;
    spurdyn_welch(welch, s->rec.accel1, s->n, s->fs, &ws, s->psd, s->freq, &s->nseg);
    /* exact bins over the first revolution: mesh harmonic k at bin k z1, sideband j at +- j */
    int nbins = 0;
    for (int k = 1; k <= s->nh; k++)
        for (int j = -s->ns; j <= s->ns; j++)
            bins[nbins++] = k * z1 + j;
    double *amp = s->side_amp;
    spurdyn_harmonics(rev, s->rec.accel1, bins, nbins, amp, NULL);
    for (int k = 0; k < s->nh; k++)
        s->harm[k] = amp[k * (2 * s->ns + 1) + s->ns];
    spurdyn_indicators_compute(s->rec.accel1, s->n, &s->ind);
    spurdyn_tsa(s->rec.accel1, s->per_rev, sim.window_revolutions, tsa);
    /* difference signal: TSA less mesh harmonics, their first sidebands and shaft order 1 */
    spurdyn_remove_regular(rev, tsa, z1, 1, 1, res);
    s->fm4 = spurdyn_fm4(res, s->per_rev);
    /* residual: TSA less mesh harmonics and shaft order 1 */
    spurdyn_remove_regular(rev, tsa, z1, 1, 0, res);
    s->na4 = spurdyn_na4(res, s->per_rev, NULL, 0);
done:
    spurdyn_spectrum_destroy(welch);
    spurdyn_spectrum_destroy(rev);
    free(tsa);
    free(res);
    free(bins);
    return rc;
}

static json_t *to_json(const spec_run *s)
{
    json_t *o = json_object();
    const double fr = s->r.mesh_frequency_hz / s->d.m.geometry.params.teeth[0];
    json_object_set_new(o, "command", json_string("spectrum"));
    json_object_set_new(o, "spurdyn_version", json_string(SPURDYN_VERSION_STRING));
    json_object_set_new(o, "study", json_string(s->d.cfg.base.name));
    json_object_set_new(o, "signal", json_string("pinion bearing acceleration [m/s^2]"));
    json_object_set_new(o, "mesh_frequency_hz", json_real(s->r.mesh_frequency_hz));
    json_object_set_new(o, "rotation_frequency_hz", json_real(fr));
    json_object_set_new(o, "sample_rate_hz", json_real(s->fs));
    json_object_set_new(o, "revolutions", json_integer((json_int_t)(s->n / s->per_rev)));
    json_t *w = json_object();
    json_object_set_new(w, "segment", json_integer((json_int_t)(2 * (s->nb - 1))));
    json_object_set_new(w, "segments", json_integer(s->nseg));
    json_object_set_new(w, "resolution_hz", json_real(s->freq[1]));
    json_object_set_new(w, "window", json_string("hann, 50 % overlap, one-sided PSD"));
    json_object_set_new(o, "welch", w);
    size_t kmax = 1;
    for (size_t k = 1; k < s->nb; k++)
        if (s->psd[k] > s->psd[kmax])
            kmax = k;
    json_object_set_new(o, "psd_peak_hz", json_real(s->freq[kmax]));
    json_t *h = json_array();
    for (int k = 0; k < s->nh; k++)
        json_array_append_new(h, json_real(s->harm[k]));
    json_object_set_new(o, "mesh_harmonics", h);
    json_t *hq = json_array();
    for (int k = 0; k < s->r.nharmonics; k++)
        json_array_append_new(hq, json_real(s->r.mesh_harmonics[k]));
    json_object_set_new(o, "mesh_harmonics_quadrature", hq);
    json_object_set_new(o, "rms_bearing_accel", json_real(s->r.rms_accel[0]));
    json_object_set_new(o, "note",
                        json_string("mesh_harmonics, sidebands and indicators come from the "
                                    "uniform samples (a sample on a force jump takes the mean of "
                                    "its two sides); mesh_harmonics_quadrature and "
                                    "rms_bearing_accel are the continuous-time values"));
    json_t *sb = json_array();
    for (int k = 1; k <= s->nh; k++)
        for (int j = -s->ns; j <= s->ns; j++) {
            if (j == 0)
                continue;
            json_t *e = json_object();
            json_object_set_new(e, "harmonic", json_integer(k));
            json_object_set_new(e, "order", json_integer(j));
            json_object_set_new(e, "frequency_hz", json_real(k * s->r.mesh_frequency_hz + j * fr));
            json_object_set_new(e, "amplitude",
                                json_real(s->side_amp[(k - 1) * (2 * s->ns + 1) + j + s->ns]));
            json_array_append_new(sb, e);
        }
    json_object_set_new(o, "sidebands", sb);
    json_t *ind = json_object();
    json_object_set_new(ind, "rms", json_real(s->ind.rms));
    json_object_set_new(ind, "peak", json_real(s->ind.peak));
    json_object_set_new(ind, "crest_factor", json_real(s->ind.crest_factor));
    json_object_set_new(ind, "kurtosis", json_real(s->ind.kurtosis));
    json_object_set_new(ind, "fm4", json_real(s->fm4));
    json_object_set_new(ind, "na4", json_real(s->na4));
    json_object_set_new(o, "indicators", ind);
    json_t *ss = json_object();
    json_object_set_new(ss, "converged", json_boolean(s->r.converged));
    json_object_set_new(ss, "periods", json_integer(s->r.periods));
    json_object_set_new(o, "steady_state", ss);
    return o;
}

static int stage_outputs(spurdyn_output *out, const void *ctx)
{
    const spec_run *s = ctx;
    int rc = EXIT_RUNTIME;
    double *rows = malloc(sizeof(double) * s->nb * 2);
    double mx[2 * SPURDYN_MAX_HARMONICS * 3], my[2 * SPURDYN_MAX_HARMONICS * 3];
    if (!rows)
        goto done;
    double top = 0, bottom = INFINITY;
    for (size_t k = 0; k < s->nb; k++) {
        rows[2 * k] = s->freq[k];
        rows[2 * k + 1] = s->psd[k];
        top = fmax(top, s->psd[k]);
        if (s->psd[k] > 0)
            bottom = fmin(bottom, s->psd[k]);
    }
    static const char *headers[] = {"freq_hz", "psd_accel_pinion_m2_s4_per_hz"};
    if (spurdyn_output_csv(out, "psd.csv", 2, headers, rows, s->nb))
        goto done;
    /* The figure: up to 25 kHz (the mesh modes and harmonics), eight decades
     * below the peak; the CSV keeps everything. */
    size_t nplot = 0;
    double *pf = malloc(sizeof(double) * s->nb), *pp = malloc(sizeof(double) * s->nb);
    if (!pf || !pp) {
        free(pf);
        free(pp);
        goto done;
    }
    bottom = fmax(bottom, top * 1e-8);
    for (size_t k = 0; k < s->nb && s->freq[k] <= 25e3; k++, nplot++) {
        pf[k] = s->freq[k];
        pp[k] = fmax(s->psd[k], bottom);
    }
    /* mesh harmonics marked by vertical lines (NaN separates them) */
    int nm = 0;
    for (int k = 1; k <= s->nh && nm + 3 <= (int)(sizeof mx / sizeof mx[0]); k++) {
        double f = k * s->r.mesh_frequency_hz;
        mx[nm] = f, my[nm++] = bottom;
        mx[nm] = f, my[nm++] = top;
        mx[nm] = NAN, my[nm++] = NAN;
    }
    spurdyn_figure fig = {.name = "psd", .npanels = 1};
    fig.panel[0] = (spurdyn_plot_panel){
        .title = "Welch PSD of the pinion bearing acceleration (mesh harmonics marked)",
        .xlabel = "frequency [Hz]",
        .ylabel = "PSD [(m/s^2)^2/Hz]",
        .logy = 1,
        .nseries = 2,
        .series = {{pf, pp, nplot, "PSD", 0}, {mx, my, (size_t)nm, "k f_m", 0}}};
    int bad = spurdyn_output_figure(out, &fig);
    free(pf);
    free(pp);
    if (bad)
        goto done;
    json_t *j = to_json(s);
    char *text = json_dumps(j, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    json_decref(j);
    if (!text || spurdyn_output_text(out, "spectrum.json", text)) {
        free(text);
        goto done;
    }
    free(text);
    rc = EXIT_OK;
done:
    free(rows);
    return rc != EXIT_OK;
}

static int run_spectrum(const cli_options *opt, spurdyn_study *study)
{
    spec_run s;
    memset(&s, 0, sizeof s);
    int rc = compute(opt, study, &s);
    if (!rc && opt->out_dir)
        rc = cli_write_outputs(opt, study, stage_outputs, &s);
    if (!rc) {
        if (opt->json) {
            rc = cli_print_json(to_json(&s));
        } else {
            printf("spurdyn spectrum: %s, pinion bearing acceleration over %zu revolutions\n\n",
                   s.d.cfg.base.name, s.n / s.per_rev);
            printf("  Welch PSD: %d segments of %zu samples (%.2f Hz), Hann, 50 %% overlap\n",
                   s.nseg, 2 * (s.nb - 1), s.freq[1]);
            printf("  mesh frequency [Hz] %.6g; amplitudes at k f_m [m/s^2]:",
                   s.r.mesh_frequency_hz);
            for (int k = 0; k < s.nh; k++)
                printf(" %.4g", s.harm[k]);
            printf("\n  RMS %.4g m/s^2, peak %.4g, crest factor %.3f, kurtosis %.3f, FM4 %.3f, "
                   "NA4 %.3f\n",
                   s.ind.rms, s.ind.peak, s.ind.crest_factor, s.ind.kurtosis, s.fm4, s.na4);
        }
    }
    spurdyn_sim_record_free(&s.rec);
    free(s.psd);
    free(s.freq);
    free(s.side_amp);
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
