/* Welch PSD, exact-bin harmonics and condition indicators (FFTW). */
#include "spurdyn/signal.h"

#include <complex.h>
#include <fftw3.h>
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

struct spurdyn_spectrum {
    size_t n;
    double *in, *back;
    fftw_complex *out, *spec;
    fftw_plan plan, inverse;
};

void spurdyn_welch_settings_defaults(spurdyn_welch_settings *s)
{
    s->segment = 4096;
    s->overlap = 0.5;
    s->detrend = 1;
}

spurdyn_status spurdyn_spectrum_create(size_t n, spurdyn_spectrum **out)
{
    *out = NULL;
    if (n < 2 || n > ((size_t)1 << 28))
        return SPURDYN_ERR_INVALID_ARG;
    spurdyn_spectrum *sp = calloc(1, sizeof *sp);
    if (!sp)
        return SPURDYN_ERR_NOMEM;
    sp->n = n;
    sp->in = fftw_alloc_real(n);
    sp->back = fftw_alloc_real(n);
    sp->out = fftw_alloc_complex(n / 2 + 1);
    sp->spec = fftw_alloc_complex(n / 2 + 1);
    if (!sp->in || !sp->out || !sp->back || !sp->spec) {
        spurdyn_spectrum_destroy(sp);
        return SPURDYN_ERR_NOMEM;
    }
    /* FFTW's planner is not thread-safe: one thread plans at a time */
#pragma omp critical(spurdyn_fftw_planner)
    {
        sp->plan = fftw_plan_dft_r2c_1d((int)n, sp->in, sp->out, FFTW_ESTIMATE);
        sp->inverse = fftw_plan_dft_c2r_1d((int)n, sp->spec, sp->back, FFTW_ESTIMATE);
    }
    if (!sp->plan || !sp->inverse) {
        spurdyn_spectrum_destroy(sp);
        return SPURDYN_ERR_NOMEM;
    }
    *out = sp;
    return SPURDYN_OK;
}

void spurdyn_spectrum_destroy(spurdyn_spectrum *sp)
{
    if (!sp)
        return;
#pragma omp critical(spurdyn_fftw_planner)
    {
        if (sp->plan)
            fftw_destroy_plan(sp->plan);
        if (sp->inverse)
            fftw_destroy_plan(sp->inverse);
    }
    fftw_free(sp->in);
    fftw_free(sp->back);
    fftw_free(sp->out);
    fftw_free(sp->spec);
    free(sp);
}

size_t spurdyn_spectrum_length(const spurdyn_spectrum *sp)
{
    return sp->n;
}

spurdyn_status spurdyn_welch(spurdyn_spectrum *sp, const double *x, size_t n, double fs,
                             const spurdyn_welch_settings *s, double *psd, double *freq, int *nseg)
{
    const size_t L = sp ? sp->n : 0;
    if (!sp || !x || !psd || !s || !(fs > 0.0) || L > n || !(s->overlap >= 0.0) ||
        !(s->overlap <= 0.95))
        return SPURDYN_ERR_INVALID_ARG;
    size_t step = (size_t)floor((double)L * (1.0 - s->overlap));
    if (step < 1)
        step = 1;
    const size_t nb = L / 2 + 1;
    double wss = 0.0;
    for (size_t i = 0; i < L; i++) {
        double w = 0.5 - 0.5 * cos(2.0 * M_PI * (double)i / (double)L); /* periodic Hann */
        wss += w * w;
    }
    memset(psd, 0, sizeof(double) * nb);
    int count = 0;
    for (size_t start = 0; start + L <= n; start += step) {
        double mean = 0.0;
        if (s->detrend) {
            for (size_t i = 0; i < L; i++)
                mean += x[start + i];
            mean /= (double)L;
        }
        for (size_t i = 0; i < L; i++) {
            double w = 0.5 - 0.5 * cos(2.0 * M_PI * (double)i / (double)L);
            sp->in[i] = w * (x[start + i] - mean);
        }
        fftw_execute(sp->plan);
        for (size_t k = 0; k < nb; k++) {
            double re = creal(sp->out[k]), im = cimag(sp->out[k]);
            psd[k] += re * re + im * im;
        }
        count++;
    }
    /* one-sided: double every bin but DC and (for even L) Nyquist */
    for (size_t k = 0; k < nb; k++) {
        double one_sided = (k == 0 || (L % 2 == 0 && k == L / 2)) ? 1.0 : 2.0;
        psd[k] *= one_sided / (fs * wss * count);
        if (freq)
            freq[k] = (double)k * fs / (double)L;
    }
    if (nseg)
        *nseg = count;
    return SPURDYN_OK;
}

spurdyn_status spurdyn_harmonics(spurdyn_spectrum *sp, const double *x, const int *bins, int nbins,
                                 double *amp, double *phase)
{
    if (!sp || !x || !bins || !amp || nbins < 0)
        return SPURDYN_ERR_INVALID_ARG;
    const size_t n = sp->n;
    memcpy(sp->in, x, sizeof(double) * n);
    fftw_execute(sp->plan);
    for (int i = 0; i < nbins; i++) {
        if (bins[i] < 0 || (size_t)bins[i] > n / 2)
            return SPURDYN_ERR_RANGE;
        double complex X = sp->out[bins[i]];
        bool edge = bins[i] == 0 || (n % 2 == 0 && (size_t)bins[i] == n / 2);
        amp[i] = (edge ? 1.0 : 2.0) * cabs(X) / (double)n;
        if (phase)
            phase[i] = carg(X);
    }
    return SPURDYN_OK;
}

/* Mean and second and fourth central moments of x[0..n-1], n > 0. */
static void moments(const double *x, size_t n, double *mean_out, double *m2, double *m4)
{
    double mean = 0.0;
    for (size_t i = 0; i < n; i++)
        mean += x[i];
    mean /= (double)n;
    double s2 = 0.0, s4 = 0.0;
    for (size_t i = 0; i < n; i++) {
        double d = x[i] - mean;
        s2 += d * d;
        s4 += d * d * d * d;
    }
    *mean_out = mean;
    *m2 = s2 / (double)n;
    *m4 = s4 / (double)n;
}

void spurdyn_indicators_compute(const double *x, size_t n, spurdyn_indicators *o)
{
    memset(o, 0, sizeof *o);
    if (n == 0)
        return;
    double peak = 0.0, sq = 0.0;
    for (size_t i = 0; i < n; i++) {
        sq += x[i] * x[i];
        peak = fmax(peak, fabs(x[i]));
    }
    double mean, m2, m4;
    moments(x, n, &mean, &m2, &m4);
    o->mean = mean;
    o->rms = sqrt(sq / (double)n);
    o->peak = peak;
    o->crest_factor = o->rms > 0.0 ? peak / o->rms : 0.0;
    o->kurtosis = m2 > 0.0 ? m4 / (m2 * m2) : 0.0;
}

spurdyn_status spurdyn_tsa(const double *x, size_t per_rev, int revolutions, double *tsa)
{
    if (!x || !tsa || per_rev == 0 || revolutions < 1)
        return SPURDYN_ERR_INVALID_ARG;
    for (size_t i = 0; i < per_rev; i++) {
        double acc = 0.0;
        for (int r = 0; r < revolutions; r++)
            acc += x[(size_t)r * per_rev + i];
        tsa[i] = acc / revolutions;
    }
    return SPURDYN_OK;
}

spurdyn_status spurdyn_remove_regular(spurdyn_spectrum *sp, const double *tsa, int z,
                                      int shaft_orders, int sidebands, double *out)
{
    if (!sp || !tsa || !out || z < 1 || shaft_orders < 0 || sidebands < 0)
        return SPURDYN_ERR_INVALID_ARG;
    const size_t n = sp->n, nb = n / 2 + 1;
    memcpy(sp->in, tsa, sizeof(double) * n);
    fftw_execute(sp->plan);
    sp->out[0] = 0.0; /* the mean */
    for (int k = 1; k <= shaft_orders && (size_t)k < nb; k++)
        sp->out[k] = 0.0;
    for (size_t m = (size_t)z; m < nb; m += (size_t)z)
        for (int j = -sidebands; j <= sidebands; j++) {
            long b = (long)m + j;
            if (b >= 0 && (size_t)b < nb)
                sp->out[b] = 0.0;
        }
    memcpy(sp->spec, sp->out, sizeof(fftw_complex) * nb);
    fftw_execute(sp->inverse); /* unnormalised c2r */
    for (size_t i = 0; i < n; i++)
        out[i] = sp->back[i] / (double)n;
    return SPURDYN_OK;
}

double spurdyn_fm4(const double *d, size_t n)
{
    if (!d || n < 2)
        return NAN;
    double mean, m2, m4;
    moments(d, n, &mean, &m2, &m4);
    return m2 > 0.0 ? m4 / (m2 * m2) : (double)NAN;
}

double spurdyn_na4(const double *r, size_t n, const double *variances, int nprev)
{
    if (!r || n < 2 || nprev < 0)
        return NAN;
    double mean, m2, m4;
    moments(r, n, &mean, &m2, &m4);
    double vsum = m2;
    for (int j = 0; j < nprev; j++)
        vsum += variances[j];
    double vmean = vsum / (nprev + 1);
    return vmean > 0.0 ? m4 / (vmean * vmean) : (double)NAN;
}
