/* Private to src/model and src/sim: one integration run of a model (the
 * solver's context, its segment between breakpoints and its grid cache)
 * and the outputs at a point of it. Users integrate through simulate.h
 * (spurdyn_simulate, spurdyn_batch, spurdyn_trajectory). */
#ifndef SPURDYN_MODEL_RUN_H
#define SPURDYN_MODEL_RUN_H

#include <stdbool.h>
#include <stddef.h>

#include "spurdyn/model.h"
#include "spurdyn/solver.h"

/* Quadratures integrated with the state, in this order after the 12 states. */
typedef enum spurdyn_aux_flags {
    SPURDYN_AUX_RMS = 1, /* int yddot_1^2, int yddot_2^2, int [no drive contact] dt, int delta dt */
    SPURDYN_AUX_RMS1 = 8,      /* int yddot_1^2 only (the transient's steady-state test) */
    SPURDYN_AUX_HARMONICS = 2, /* int yddot_1 cos(h w t), int yddot_1 sin(h w t) per harmonic */
    /* input, dissipated (dampers), parametric (-1/2 sum kdot g^2), excitation (sum F_j edot_j),
     * separation (energy of pairs whose force is clipped at zero) */
    SPURDYN_AUX_ENERGY = 4,
} spurdyn_aux_flags;

/* One integration run of a model: the solver's context. Fill it with
 * spurdyn_model_run_init(), then spurdyn_model_system() gives the ODE. */
typedef struct spurdyn_model_run {
    const spurdyn_model *model;
    unsigned aux;
    double omega; /* fundamental of the harmonic quadratures [rad/s] */
    int nharm;
    double harm[SPURDYN_MAX_HARMONICS];   /* multiples of omega */
    bool integer_harmonics;               /* harm = 1, 2, ..., nharm */
    size_t off_rms, off_harm, off_energy; /* offsets of each block in y */
    size_t dim;
    /* The current step part between breakpoints, set by the segment
     * callback so that every stage of a step sees the same pairs. */
    long seg_cycle;          /* mesh count of the newest pair on the path */
    int seg_first;           /* slots seg_first .. seg_pairs-1 can touch: on the path of */
    int seg_pairs;           /* contact, or with extended contact within reach of it */
    long seg_pulse;          /* the defect pulse under way, or -1 */
    int seg_pulse_slot;      /* the slot of the defective pair during the pulse, or -1 */
    double seg_offset[8];    /* per slot: the pair's profile error [m] */
    int seg_piece[8][2];     /* per slot: the measured curves' pieces at the segment's middle */
    double seg_kfactor[8];   /* per slot: stiffness factor (lost pit area) */
    double seg_kpiece[8];    /* per slot: ISO / constant pair stiffness on this segment */
    double seg_relief[8][2]; /* per slot: amount x flanks of each relief branch acting here */
    double seg_lo, seg_hi;   /* the breakpoints around the segment */
    bool seg_valid;
    /* Optional grid cache (spurdyn_model_run_cache): k, dk/ds, e, de/ds of
     * every slot at the 2N + 1 half-step times of a mesh cycle, which is
     * where fixed-step RK4 aligned to the mesh period evaluates. */
    int cache_n;         /* 2N, or 0 without a cache */
    const double *cache; /* (2N + 1) x 8 slots x 8 (k, dk, relief branches, corner gap) */
    const double *trig;  /* (2N + 1) x (cos, sin) of omega t on the grid, when omega is the
                            mesh frequency; else NULL */
} spurdyn_model_run;

void spurdyn_model_run_init(spurdyn_model_run *run, const spurdyn_model *m, unsigned aux,
                            double omega, int nharm, const double *harm);
void spurdyn_model_system(spurdyn_model_run *run, spurdyn_ode_system *sys);

/* The tip-corner gap the model uses at a roll outside the path of contact
 * (the series of spurdyn_geometry_extended_separation; 0 on the path and
 * without extended contact) [m], and its slope d/droll into *slope. */
double spurdyn_model_corner_gap(const spurdyn_model *m, double roll, double *slope);

/* Number of doubles a grid cache for steps_per_mesh needs. */
size_t spurdyn_model_cache_size(int steps_per_mesh);
/* Fills buf (spurdyn_model_cache_size doubles, owned by the caller; the
 * slots of the model's most pairs in mesh, the rest is never read) and
 * attaches it to the run: stiffness and relief are then read from the grid
 * wherever a stage falls on it, with identical values. */
void spurdyn_model_run_cache(spurdyn_model_run *run, int steps_per_mesh, double *buf);
/* Whether the grid caches of a and b (at any one steps_per_mesh) hold the
 * same rows: the same path, pairs, stiffness curve and relief shape (the
 * relief amount and profile errors are not in the rows). */
bool spurdyn_model_same_grid(const spurdyn_model *a, const spurdyn_model *b);
/* The grid's (2N + 1) x (cos, sin) of the mesh frequency, as a run's trig. */
void spurdyn_model_grid_trig(int steps_per_mesh, double *out);
/* spurdyn_model_run_cache for a buffer that holds the rows of the same
 * model at the same steps_per_mesh already (filled for another run of it):
 * only the run's harmonic cos and sin are made, copied from trig when it
 * is given ((2N + 1) x (cos, sin), as a run's trig). */
void spurdyn_model_run_cache_reuse(spurdyn_model_run *run, int steps_per_mesh, double *buf,
                                   const double *trig);

/* Sets the run's segment to the one that ends at t (its left limit), so that
 * jumps at t itself are accounted for by the first step from t. */
void spurdyn_model_run_start(spurdyn_model_run *run, double t);

/* The right-hand side, reentrant and allocation-free (ctx: spurdyn_model_run). */
int spurdyn_model_rhs(double t, const double *y, double *dydt, void *ctx);

/* Whether the run's right-hand side takes the fast path on the grid (a
 * grid cache, energy stiffness, no eccentricity or area pit, RMS or RMS
 * and integer harmonics): only then can a lane kernel stand in for it. */
bool spurdyn_model_run_fast(const spurdyn_model_run *run);
/* The pulse pit's force at t while pulse `pulse` (seg_pulse) is under way,
 * which the defective pair's force adds [N] (for lanes: the same code). */
double spurdyn_model_pulse_force(const spurdyn_model *m, long pulse, double t);
/* Row layout of the grid cache (spurdyn_model_run_cache): per row (2N + 1
 * rows) SPURDYN_CACHE_PAIRS slots of SPURDYN_CACHE_STRIDE values: k,
 * dk/ds, the relief branches (value, slope at E; value, slope at A), then
 * the tip-corner gap and its slope (0 on the path of contact). */
enum { SPURDYN_CACHE_PAIRS = 8, SPURDYN_CACHE_STRIDE = 8 };

typedef struct spurdyn_model_output {
    double accel[2];  /* yddot_1, yddot_2 [m/s^2] */
    double dte;       /* delta = r_b1 phi_1 - r_b2 phi_2 + y_2 - y_1 [m] */
    double dte_rate;  /* its time derivative [m/s] */
    double force;     /* F [N] */
    int contact;      /* pairs in drive-side contact; -1 back-side; 0 separated */
    double stiffness; /* sum of the pair stiffnesses in mesh [N/m] */
} spurdyn_model_output;

/* Outputs at (t, y) in the run's current segment (t inside or at its ends). */
void spurdyn_model_output_at(const spurdyn_model_run *run, double t, const double *y,
                             spurdyn_model_output *o);

/* The same for a sample of a signal: where t is a breakpoint (the force and
 * accelerations jump there) the mean of the two one-sided values, the
 * sampling convention that keeps a Fourier sum second-order accurate;
 * `contact` is then the right-hand side's. */
void spurdyn_model_sample_at(const spurdyn_model_run *run, double t, const double *y,
                             spurdyn_model_output *o);
/* The one-sided outputs at t: sides[0] from the left, sides[1] from the
 * right; true when t is a breakpoint (else both are output_at's). The
 * suprema of a window take both sides, its samples their mean
 * (spurdyn_model_sample_mean, as spurdyn_model_sample_at). */
bool spurdyn_model_sample_sides(const spurdyn_model_run *run, double t, const double *y,
                                spurdyn_model_output sides[2]);
void spurdyn_model_sample_mean(const spurdyn_model_output sides[2], spurdyn_model_output *o);

#endif
