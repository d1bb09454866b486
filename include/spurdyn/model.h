/*
 * The six-degree-of-freedom nonlinear model (Ozguven 1991; docs/model.md):
 * motor, pinion, gear and load rotations and pinion and gear translations
 * along the line of action, coupled by the per-pair mesh contact of
 * contact.h (time-varying stiffness, relief, profile errors, eccentricity,
 * backlash with tooth separation and back-side contact) and an optional
 * localized tooth defect. SI units.
 *
 * Rotations are a nominal rigid-body rotation plus a deviation,
 * theta_i = Omega_i t + phi_i; the state is
 *   y = [phi_D, phi_1, phi_2, phi_L, y_1, y_2, and their six velocities]
 * followed by optional quadratures (RMS, harmonic and energy integrals)
 * that the solver integrates with the state.
 */
#ifndef SPURDYN_MODEL_H
#define SPURDYN_MODEL_H

#include <stdbool.h>
#include <stddef.h>

#include "spurdyn/contact.h"
#include "spurdyn/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct spurdyn_system_params {
    double inertia[4]; /* I_D, I_1, I_2, I_L [kg m^2]; case A 4.3e-3, 2.7e-4, 2.7e-3, 4.5e-3 */
    double mass[2];    /* m_1, m_2 bearing-block masses [kg]; case A 1.8, 2.5 */
    double bearing_stiffness[2];  /* k_1, k_2 [N/m]; case A 1e8 */
    double shaft_stiffness[2];    /* k_t1 (motor-pinion), k_t2 (gear-load) [N m/rad]; case A 1e5 */
    double bearing_damping_ratio; /* zeta of each bearing, c = 2 zeta sqrt(k m); case A 0.05 */
    double shaft_damping_ratio; /* zeta of each shaft, c_t = 2 zeta sqrt(k_t I_red); case A 0.05 */
    double mesh_damping_ratio;  /* zeta_m, c_m = 2 zeta_m sqrt(k_mean m_e); case A 0.07 */
    double backlash;            /* total normal backlash B [m]; case A 100e-6 */
} spurdyn_system_params;

/* Case A (Chaari et al. 2012, completed as a six-DOF system). */
void spurdyn_system_params_defaults(spurdyn_system_params *p);
spurdyn_status spurdyn_system_params_validate(const spurdyn_system_params *p,
                                              spurdyn_diagnostic *diag);

/* ---- localized defect (pitting) ---------------------------------------- */

typedef enum spurdyn_defect_model {
    /* Decaying half-sine force pulse k_h f x(tau) (seed eq. 11, reconstructed;
     * see docs/defect.md). */
    SPURDYN_DEFECT_PULSE = 0,
    /* Lost contact area: the pit's share f/b of the pair stiffness is
     * removed while the contact crosses it. */
    SPURDYN_DEFECT_AREA = 1,
} spurdyn_defect_model;

typedef enum spurdyn_defect_velocity {
    SPURDYN_DEFECT_VELOCITY_PROFILE = 0, /* v_a = Omega_i rho_i: contact speed over the flank */
    SPURDYN_DEFECT_VELOCITY_LINE = 1,    /* v_a = Omega_1 r_b1: speed along the line of action */
} spurdyn_defect_velocity;

typedef struct spurdyn_defect_params {
    bool enabled;               /* default false */
    spurdyn_defect_model model; /* default PULSE */
    int gear;                   /* 0: a pinion tooth, 1: a gear tooth; default 0 */
    int tooth;                  /* index of the defective tooth; default 0 */
    bool at_pitch;              /* pit centred on the pitch point; default true */
    double position;            /* otherwise: pit start as roll from contact start A [m] */
    double face_width;          /* f, pit width across the face [m]; default 2e-3 */
    double profile_width;       /* b_p, pit width along the profile [m]; default 1e-3 */
    double pulse_height;        /* k_p [m]; default 5e-6 */
    double damping_ratio;       /* zeta_p of the pulse; 0 gives a plain half sine; default 0.1 */
    spurdyn_defect_velocity velocity; /* default PROFILE */
} spurdyn_defect_params;

void spurdyn_defect_params_defaults(spurdyn_defect_params *p);
spurdyn_status spurdyn_defect_params_validate(const spurdyn_defect_params *p,
                                              spurdyn_diagnostic *diag);

/* ---- the model ------------------------------------------------------------ */

enum {
    SPURDYN_Q_MOTOR = 0,
    SPURDYN_Q_PINION = 1,
    SPURDYN_Q_GEAR = 2,
    SPURDYN_Q_LOAD = 3,
    SPURDYN_Q_Y1 = 4,
    SPURDYN_Q_Y2 = 5,
    SPURDYN_STATE_DIM = 12, /* positions 0..5, velocities 6..11 */
    SPURDYN_MAX_HARMONICS = 16,
};

typedef struct spurdyn_model spurdyn_model;

/* Builds the model for one design and operating point. The contact (and
 * its table) is borrowed and must outlive the model. speed: pinion [rad/s];
 * torque: motor torque T_D [N m] (the load torque balances it). */
spurdyn_status spurdyn_model_create(const spurdyn_contact *contact,
                                    const spurdyn_system_params *system,
                                    const spurdyn_defect_params *defect, double speed,
                                    double torque, spurdyn_model **out, spurdyn_diagnostic *diag);
void spurdyn_model_destroy(spurdyn_model *m);

/* Derived quantities. */
typedef struct spurdyn_model_info {
    double mesh_period; /* T_m = 2 pi / (z1 Omega) [s] */
    double mesh_frequency_hz;
    double revolution_period;  /* pinion revolution [s] */
    int period_meshes;         /* steady period in mesh periods: 1, or the revolution /
                                  hunting period when per-tooth effects are present */
    double static_force;       /* W = T_D / r_b1 [N] */
    double static_deflection;  /* quasi-static delta at t = 0 [m] */
    double mean_stiffness;     /* k_mean [N/m] */
    double mesh_damping;       /* c_m [N s/m] */
    double equivalent_mass;    /* m_e [kg] */
    double damping[4];         /* c_t1, c_t2, c_1, c_2 */
    double defect_pulse_width; /* a [s] (0 without a pulse defect) */
    double base_radius[2];     /* r_b1, r_b2 [m] */
    double omega_max; /* the fastest rate of the dynamics [rad/s]: the largest |eigenvalue| of
                         the linearised system at the largest mesh stiffness, the pulse pit's
                         frequency, the fastest relative change of a pair's stiffness */
} spurdyn_model_info;

void spurdyn_model_info_get(const spurdyn_model *m, spurdyn_model_info *info);

/* The static equilibrium at time t (velocities zero at the nominal speed):
 * the quasi-static mesh deflection of the contact, bearings and shafts
 * deflected by the static force. y has SPURDYN_STATE_DIM entries. */
void spurdyn_model_static_state(const spurdyn_model *m, double t, double *y);

/* Linearised matrices at the mean mesh stiffness (6 x 6, row-major) in the
 * order of the state's positions. */
void spurdyn_model_matrices(const spurdyn_model *m, double M[36], double C[36], double K[36]);

typedef struct spurdyn_modes {
    int n;                       /* 5: the six DOF less the rigid-body mode */
    double frequency_hz[6];      /* ascending */
    double shape[6][6];          /* mass-normalised mode shapes */
    double mesh_energy_share[6]; /* share of strain energy in the mesh deflection */
} spurdyn_modes;

spurdyn_status spurdyn_model_modes(const spurdyn_model *m, spurdyn_modes *out);

#ifdef __cplusplus
}
#endif
#endif
