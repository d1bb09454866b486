/* The linearised model: matrices, natural modes and the fastest rate. */
#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>
#include <math.h>
#include <string.h>

#include "model_internal.h"

static void mesh_coupling(const spurdyn_model *m, double k, double c, double K[36], double C[36]);

/* The fastest rate of the dynamics [rad/s], for the choice of a fixed step:
 * the largest |lambda| of the linearised first-order system (damping
 * included) at the largest mesh stiffness of the cycle, the pulse pit's
 * frequency and decay, and the fastest relative change of a pair's
 * stiffness along the path, |dk/dt| / k. */
/* The largest |lambda| of the first-order system of M, C, K: the same
 * matrices give the same bits, so the last answer of this thread is kept
 * (designs that differ only in their relief, as an optimiser's or a
 * table's, share their linearisation; the eigen-solution was 60 % of a
 * model's build then). */
static spurdyn_status largest_eigenvalue(const double M[36], const double C[36], const double K[36],
                                         double *rate_out)
{
    static _Thread_local struct {
        bool have;
        double M[36], C[36], K[36], rate;
    } last;
    if (last.have && !memcmp(last.M, M, sizeof last.M) && !memcmp(last.C, C, sizeof last.C) &&
        !memcmp(last.K, K, sizeof last.K)) {
        *rate_out = last.rate;
        return SPURDYN_OK;
    }
    gsl_matrix *A = gsl_matrix_calloc(12, 12);
    gsl_vector_complex *ev = gsl_vector_complex_alloc(12);
    gsl_eigen_nonsymm_workspace *ws = gsl_eigen_nonsymm_alloc(12);
    spurdyn_status st = SPURDYN_ERR_NOMEM;
    if (A && ev && ws) {
        for (int i = 0; i < 6; i++) {
            gsl_matrix_set(A, i, 6 + i, 1.0);
            for (int j = 0; j < 6; j++) {
                gsl_matrix_set(A, 6 + i, j, -K[6 * i + j] / M[7 * i]);
                gsl_matrix_set(A, 6 + i, 6 + j, -C[6 * i + j] / M[7 * i]);
            }
        }
        st = gsl_eigen_nonsymm(A, ev, ws) ? SPURDYN_ERR_NUMERIC : SPURDYN_OK;
    }
    double rate = 0.0;
    for (int i = 0; !st && i < 12; i++) {
        gsl_complex z = gsl_vector_complex_get(ev, i);
        rate = fmax(rate, hypot(GSL_REAL(z), GSL_IMAG(z)));
    }
    gsl_matrix_free(A);
    gsl_vector_complex_free(ev);
    gsl_eigen_nonsymm_free(ws);
    if (!st) {
        memcpy(last.M, M, sizeof last.M);
        memcpy(last.C, C, sizeof last.C);
        memcpy(last.K, K, sizeof last.K);
        last.rate = rate;
        last.have = true;
    }
    *rate_out = rate;
    return st;
}

spurdyn_status model_fastest_rate(const spurdyn_model *m, double k_max, double *out)
{
    double M[36], C[36], K[36];
    spurdyn_model_matrices(m, M, C, K);
    mesh_coupling(m, k_max - m->k_mean, m->c_over_k * k_max - m->c_mesh, K, C);
    double rate;
    spurdyn_status st = largest_eigenvalue(M, C, K, &rate);
    if (m->pulse)
        rate = fmax(rate, hypot(m->pulse_wd, m->pulse_decay));
    if (spurdyn_mesh_view_smooth(&m->kview)) {
        const double v = m->rb1 * m->Omega;
        for (int i = 0; i <= 64; i++) {
            double dk, s = m->A + (m->E - m->A) * i / 64.0;
            double k = spurdyn_mesh_view_pair(&m->kview, s, &dk);
            if (k > 0.0)
                rate = fmax(rate, fabs(dk) * v / k);
        }
    }
    *out = rate;
    return st;
}

void spurdyn_model_matrices(const spurdyn_model *m, double M[36], double C[36], double K[36])
{
    const spurdyn_system_params *p = &m->sys;
    memset(M, 0, sizeof(double) * 36);
    memset(C, 0, sizeof(double) * 36);
    memset(K, 0, sizeof(double) * 36);
    for (int i = 0; i < 4; i++)
        M[7 * i] = p->inertia[i];
    M[28] = p->mass[0];
    M[35] = p->mass[1];
    /* shafts */
    const double kt[2] = {p->shaft_stiffness[0], p->shaft_stiffness[1]};
    const int a[2] = {0, 2}, b[2] = {1, 3};
    for (int s = 0; s < 2; s++) {
        int i = a[s], j = b[s];
        K[6 * i + i] += kt[s];
        K[6 * j + j] += kt[s];
        K[6 * i + j] -= kt[s];
        K[6 * j + i] -= kt[s];
        C[6 * i + i] += m->c_t[s];
        C[6 * j + j] += m->c_t[s];
        C[6 * i + j] -= m->c_t[s];
        C[6 * j + i] -= m->c_t[s];
    }
    K[28] += p->bearing_stiffness[0];
    K[35] += p->bearing_stiffness[1];
    C[28] += m->c_b[0];
    C[35] += m->c_b[1];
    mesh_coupling(m, m->k_mean, m->c_mesh, K, C);
}

/* Adds a mesh spring k and damper c on delta = w . q, w = (0, r_b1, -r_b2,
 * 0, -1, 1), to K and C. */
static void mesh_coupling(const spurdyn_model *m, double k, double c, double K[36], double C[36])
{
    const double w[6] = {0, m->rb1, -m->rb2, 0, -1, 1};
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++) {
            K[6 * i + j] += k * w[i] * w[j];
            C[6 * i + j] += c * w[i] * w[j];
        }
}

spurdyn_status spurdyn_model_modes(const spurdyn_model *m, spurdyn_modes *out)
{
    double M[36], C[36], K[36];
    spurdyn_model_matrices(m, M, C, K);
    /* M is diagonal: A = M^-1/2 K M^-1/2 is symmetric with eigenvalues w^2. */
    gsl_matrix *A = gsl_matrix_alloc(6, 6), *V = gsl_matrix_alloc(6, 6);
    gsl_vector *ev = gsl_vector_alloc(6);
    gsl_eigen_symmv_workspace *ws = gsl_eigen_symmv_alloc(6);
    if (!A || !V || !ev || !ws) {
        gsl_matrix_free(A);
        gsl_matrix_free(V);
        gsl_vector_free(ev);
        gsl_eigen_symmv_free(ws);
        return SPURDYN_ERR_NOMEM;
    }
    for (int i = 0; i < 6; i++)
        for (int j = 0; j < 6; j++)
            gsl_matrix_set(A, i, j, K[6 * i + j] / sqrt(M[7 * i] * M[7 * j]));
    gsl_eigen_symmv(A, ev, V, ws);
    gsl_eigen_symmv_sort(ev, V, GSL_EIGEN_SORT_VAL_ASC);
    const double w[6] = {0, m->rb1, -m->rb2, 0, -1, 1};
    memset(out, 0, sizeof *out);
    out->n = 5;
    for (int r = 1; r < 6; r++) { /* r = 0 is the rigid-body rotation */
        double lam = gsl_vector_get(ev, r);
        out->frequency_hz[r - 1] = sqrt(fmax(lam, 0.0)) / (2.0 * M_PI);
        double x[6], wx = 0.0, xKx = 0.0;
        for (int i = 0; i < 6; i++) {
            x[i] = gsl_matrix_get(V, i, r) / sqrt(M[7 * i]);
            out->shape[r - 1][i] = x[i];
        }
        for (int i = 0; i < 6; i++) {
            wx += w[i] * x[i];
            for (int j = 0; j < 6; j++)
                xKx += x[i] * K[6 * i + j] * x[j];
        }
        out->mesh_energy_share[r - 1] = m->k_mean * wx * wx / xKx;
    }
    gsl_matrix_free(A);
    gsl_matrix_free(V);
    gsl_vector_free(ev);
    gsl_eigen_symmv_free(ws);
    return SPURDYN_OK;
}
