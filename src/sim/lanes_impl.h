/* The lane kernels' body, included once per instruction set with LANES (4
 * or 8) and KERNEL_NAME defined. Every loop over l runs over the lanes; the
 * statements inside repeat the scalar path's (src/model/model.c rhs_fast,
 * motion, events; src/solver/integrator.c rk4_impl) in the same order.
 * Built with -ffp-contract=off: no fused multiply-adds, so each operation
 * rounds as the scalar one does. */
#include <math.h>

#include "lanes.h"

#define FOR_LANES for (int l = 0; l < LANES; l++)

/* The grid row of the lead lane at times t; lanes off it are flagged. */
static inline int grid_row(const lane_pack *p, const double *t, double *off)
{
    int iq[LANES];
    FOR_LANES
    {
        const double f = t[l] * p->inv_T_m[l] - p->cycle[l];
        const double q = f * p->n;
        iq[l] = (int)(q + 0.5);
        const int ok = iq[l] >= 0 && iq[l] <= p->n && fabs(q - iq[l]) < 1e-7;
        off[l] = ok ? off[l] : 1.0;
    }
    int row = iq[p->lead];
    row = row < 0 ? 0 : (row > p->n ? p->n : row);
    FOR_LANES off[l] = iq[l] == row ? off[l] : 1.0;
    return row;
}

/* The mesh force at (t, y) from the cache row: rhs_fast's loop over pairs
 * and its back-flank term. contact: pairs in drive contact, -1 back side. */
static inline void mesh_force(const lane_pack *p, const double *row, double (*y)[LANES_MAX],
                              double *F, double *contact)
{
    double delta[LANES], delta_dot[LANES], ksum[LANES];
    FOR_LANES
    {
        delta[l] = p->rb1[l] * y[1][l] - p->rb2[l] * y[2][l] + y[5][l] - y[4][l];
        delta_dot[l] = p->rb1[l] * y[7][l] - p->rb2[l] * y[8][l] + y[11][l] - y[10][l];
        F[l] = 0.0;
        ksum[l] = 0.0;
        contact[l] = 0.0;
    }
    for (int j = 0; j < LANE_PAIRS; j++) {
        const double *c = row + j * LANE_FIELDS * LANES_MAX;
        FOR_LANES
        {
            const double k = c[l];
            const double e = p->rw0[j][l] * c[LANES_MAX + l] + p->rw1[j][l] * c[3 * LANES_MAX + l] +
                             p->offset[j][l];
            const double edot =
                (p->rw0[j][l] * c[2 * LANES_MAX + l] + p->rw1[j][l] * c[4 * LANES_MAX + l]) *
                p->roll_speed[l];
            const double g = delta[l] - e;
            const int in = j < p->pairs[l];
            ksum[l] += in ? k : 0.0;
            const double Fj = k * (g + p->c_over_k[l] * (delta_dot[l] - edot));
            const int take = in && g > 0.0 && Fj > 0.0;
            F[l] += take ? Fj : 0.0;
            contact[l] += take ? 1.0 : 0.0;
        }
    }
    FOR_LANES
    {
        const double Fb = ksum[l] * (delta[l] + p->backlash[l]) + p->c_mesh[l] * delta_dot[l];
        const int back = delta[l] < -p->backlash[l] && Fb < 0.0;
        F[l] += back ? Fb : 0.0;
        contact[l] = back ? -1.0 : contact[l];
    }
}

/* dydt at stage times t from y (motion() and the quadratures of rhs_fast). */
static inline void rhs(lane_pack *p, const double *t, double (*y)[LANES_MAX],
                       double (*dy)[LANES_MAX])
{
    double F[LANES], contact[LANES];
    const int row = grid_row(p, t, p->offgrid);
    mesh_force(p, p->cache + (size_t)row * LANE_ROW, y, F, contact);
    FOR_LANES
    {
        const double tw1 = p->kt0[l] * (y[0][l] - y[1][l]) + p->ct0[l] * (y[6][l] - y[7][l]);
        const double tw2 = p->kt1[l] * (y[2][l] - y[3][l]) + p->ct1[l] * (y[8][l] - y[9][l]);
        for (int i = 0; i < 6; i++)
            dy[i][l] = y[6 + i][l];
        dy[6][l] = (p->torque[l] - tw1) * p->inv_I0[l];
        dy[7][l] = (tw1 - F[l] * p->rb1[l]) * p->inv_I1[l];
        dy[8][l] = (F[l] * p->rb2[l] - tw2) * p->inv_I2[l];
        dy[9][l] = (tw2 - p->load_torque[l]) * p->inv_I3[l];
        dy[10][l] = (F[l] - p->cb0[l] * y[10][l] - p->kb0[l] * y[4][l]) * p->inv_m0[l];
        dy[11][l] = (-F[l] - p->cb1[l] * y[11][l] - p->kb1[l] * y[5][l]) * p->inv_m1[l];
        dy[12][l] = dy[10][l] * dy[10][l];
    }
    if (!p->window)
        return;
    const double c1 = p->trig[2 * row], s1 = p->trig[2 * row + 1];
    FOR_LANES
    {
        dy[13][l] = dy[11][l] * dy[11][l];
        dy[14][l] = contact[l] > 0.0 ? 0.0 : 1.0;
        /* harmonics(): x cos(k w t), x sin(k w t) by angle addition */
        double c = c1, sn = s1;
        for (int i = 0; i < p->nharm; i++) {
            dy[15 + 2 * i][l] = dy[10][l] * c;
            dy[16 + 2 * i][l] = dy[10][l] * sn;
            const double cn = c * c1 - sn * s1;
            sn = sn * c1 + c * s1;
            c = cn;
        }
    }
}

/* The event functions at (t, y): events() of model.c. */
static inline void events(const lane_pack *p, const double *t, double (*y)[LANES_MAX],
                          double (*g)[LANES_MAX])
{
    double delta[LANES], f[LANES];
    FOR_LANES
    {
        delta[l] = p->rb1[l] * y[1][l] - p->rb2[l] * y[2][l] + y[5][l] - y[4][l];
        f[l] = t[l] * p->inv_T_m[l] - p->cycle[l];
    }
    for (int j = 0; j < LANE_PAIRS; j++)
        FOR_LANES
        {
            /* spurdyn_relief_view_branches() at the slot's roll */
            const double roll = p->roll_A[l] + (f[l] + j) * p->base_pitch[l];
            const double xE = (roll - p->relief_from_E[l]) / p->relief_length[l];
            const double xA = (p->relief_to_A[l] - roll) / p->relief_length[l];
            const int p2 = p->relief_power[l] == 2.0;
            const double bE = p2 ? xE * xE : xE, bA = p2 ? xA * xA : xA;
            const double ecc = 0.0;
            const double gj =
                delta[l] - (p->rw0[j][l] * bE + p->rw1[j][l] * bA + p->offset[j][l] + ecc);
            g[j][l] = j < p->pairs[l] ? gj : 1.0;
        }
    FOR_LANES g[LANE_PAIRS][l] = delta[l] + p->backlash[l];
}

static void step(lane_pack *p)
{
    const int n = p->dim;
    double t[LANES];
    FOR_LANES p->offgrid[l] = 0.0;
    /* rk4_impl: the stages at ta, ta + h/2 (twice) and ta + h */
    rhs(p, p->ta, p->y, p->k1);
    FOR_LANES t[l] = p->ta[l] + 0.5 * p->h[l];
    for (int i = 0; i < n; i++)
        FOR_LANES p->tmp[i][l] = p->y[i][l] + 0.5 * p->h[l] * p->k1[i][l];
    rhs(p, t, p->tmp, p->k2);
    for (int i = 0; i < n; i++)
        FOR_LANES p->tmp[i][l] = p->y[i][l] + 0.5 * p->h[l] * p->k2[i][l];
    rhs(p, t, p->tmp, p->k3);
    for (int i = 0; i < n; i++)
        FOR_LANES p->tmp[i][l] = p->y[i][l] + p->h[l] * p->k3[i][l];
    FOR_LANES t[l] = p->ta[l] + p->h[l];
    rhs(p, t, p->tmp, p->k4);
    double h6[LANES];
    FOR_LANES h6[l] = p->h[l] / 6.0;
    for (int i = 0; i < n; i++)
        FOR_LANES p->trial[i][l] = p->y[i][l] + h6[l] * (p->k1[i][l] + 2.0 * p->k2[i][l] +
                                                         2.0 * p->k3[i][l] + p->k4[i][l]);
    events(p, p->ta, p->y, p->g0);
    events(p, p->tb, p->trial, p->g1);
}

static void commit(lane_pack *p)
{
    for (int i = 0; i < p->dim; i++)
        FOR_LANES p->y[i][l] = p->commit[l] != 0.0 ? p->trial[i][l] : p->y[i][l];
}

static void output(lane_pack *p)
{
    double contact[LANES];
    FOR_LANES p->out_offgrid[l] = 0.0;
    const int row = grid_row(p, p->tb, p->out_offgrid);
    mesh_force(p, p->cache + (size_t)row * LANE_ROW, p->y, p->force, contact);
    FOR_LANES p->dte[l] = p->rb1[l] * p->y[1][l] - p->rb2[l] * p->y[2][l] + p->y[5][l] - p->y[4][l];
}

#define STR2(x) #x
#define STR(x)  STR2(x)

const lane_kernel *KERNEL_NAME(void)
{
    static const lane_kernel k = {LANES, STR(KERNEL_NAME), step, commit, output};
    return &k;
}
