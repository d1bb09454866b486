/*
 * Signal processing for uniformly sampled signals: Welch power spectral
 * density, coherent amplitudes at exact bins (mesh harmonics and sidebands
 * over a whole number of periods), and condition indicators (RMS, peak, crest
 * factor, kurtosis, the time-synchronous average, FM4 and NA4). Knows
 * nothing about gears beyond "harmonic k of a period that fits the record".
 *
 * FFTW plans are made once per engine in spurdyn_spectrum_create; creating
 * and destroying engines is serialised (FFTW's planner is not thread-safe),
 * and each engine is used by one thread at a time.
 */
#ifndef SPURDYN_SIGNAL_H
#define SPURDYN_SIGNAL_H

#include <stddef.h>

#include "spurdyn/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct spurdyn_welch_settings {
    size_t segment; /* samples per segment (nperseg); default 4096 (clamped to the signal) */
    double overlap; /* fraction of a segment shared with the next; [0, 0.95]; default 0.5 */
    int detrend;    /* 1: remove each segment's mean (SciPy's 'constant'); default 1 */
} spurdyn_welch_settings;

void spurdyn_welch_settings_defaults(spurdyn_welch_settings *s);

/* Engine: an FFTW real-to-complex plan of one length with its buffers. */
typedef struct spurdyn_spectrum spurdyn_spectrum;

spurdyn_status spurdyn_spectrum_create(size_t n, spurdyn_spectrum **out);
void spurdyn_spectrum_destroy(spurdyn_spectrum *sp);
size_t spurdyn_spectrum_length(const spurdyn_spectrum *sp);

/* Welch's averaged modified periodogram with a Hann window: the one-sided
 * PSD [unit^2/Hz] at f_i = i fs / segment, i = 0 .. segment/2 (psd and freq
 * have segment/2 + 1 entries; freq may be NULL). The engine's length must
 * be the segment length. Returns the number of segments averaged in *nseg. */
spurdyn_status spurdyn_welch(spurdyn_spectrum *sp, const double *x, size_t n, double fs,
                             const spurdyn_welch_settings *s, double *psd, double *freq, int *nseg);

/* Coherent amplitude and phase at exact bins: x spans a whole number of
 * periods of the fundamental (n samples, engine length n); bins[i] are
 * harmonics of 1/(record length). amp[i] = 2 |X_b| / n (|X_0| / n at DC);
 * phase[i] (may be NULL) of the cosine, in rad. */
spurdyn_status spurdyn_harmonics(spurdyn_spectrum *sp, const double *x, const int *bins, int nbins,
                                 double *amp, double *phase);

/* ---- condition indicators ---------------------------------------------- */

typedef struct spurdyn_indicators {
    double mean, rms, peak, crest_factor, kurtosis; /* kurtosis: m4 / m2^2 (3 for Gaussian) */
} spurdyn_indicators;

void spurdyn_indicators_compute(const double *x, size_t n, spurdyn_indicators *out);

/* Time-synchronous average of x over `revolutions` revolutions of
 * `per_rev` samples each (x has revolutions * per_rev samples): tsa[per_rev]. */
spurdyn_status spurdyn_tsa(const double *x, size_t per_rev, int revolutions, double *tsa);

/* Removes from a TSA of one revolution (engine length per_rev) the regular
 * meshing components: harmonics of the mesh (bins k z, k >= 1, up to
 * Nyquist) and of the shaft (bins 1 .. shaft_orders), and, for the
 * difference signal, the first `sidebands` sidebands k z +- j of each mesh
 * harmonic. Writes the result to out. */
spurdyn_status spurdyn_remove_regular(spurdyn_spectrum *sp, const double *tsa, int z,
                                      int shaft_orders, int sidebands, double *out);

/* FM4 = kurtosis of the difference signal d (Stewart 1977):
 * N sum (d - mean)^4 / (sum (d - mean)^2)^2. */
double spurdyn_fm4(const double *d, size_t n);

/* NA4 of the residual r of record M, normalised by the mean variance of the
 * residuals of the records so far (Zakrajsek et al. 1993):
 * NA4 = [1/N sum (r - mean)^4] / [1/M sum_j var_j]^2. With M = 1 it is the
 * residual's kurtosis. variances: the earlier records' residual variances
 * (may be NULL with nprev = 0). */
double spurdyn_na4(const double *r, size_t n, const double *variances, int nprev);

#ifdef __cplusplus
}
#endif
#endif
