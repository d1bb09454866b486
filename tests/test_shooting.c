/* Hybrid shooting for the periodic steady state: the shot
 * orbit is the one a long transient from static equilibrium reaches; a
 * period-2 response is found as period 2; an unstable orbit is rejected and
 * the transient goes on. References: the same model integrated by the
 * transient to a 1e-9 steady-state tolerance (a convergence argument: the
 * period-to-period change bounds the distance to the orbit by
 * change / (1 - |multiplier|)). */
#include <math.h>
#include <string.h>

#include "spurdyn/optim.h"
#include "spurdyn/study.h"
#include "tap.h"

static spurdyn_sim_result run_w(const char *const *sets, bool shooting, double steady_tol,
                                bool one_period)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    for (int i = 0; sets[i]; i++)
        if (spurdyn_study_assign(s, sets[i], NULL))
            printf("# bad set %s\n", sets[i]);
    spurdyn_study_config cfg;
    spurdyn_study_resolve(s, &cfg, NULL);
    spurdyn_case c = cfg.base;
    c.sim.shooting = shooting;
    c.sim.steady_tol = steady_tol;
    c.sim.max_mesh_periods = 50000;
    c.sim.one_period_window = one_period;
    spurdyn_sim_result r;
    spurdyn_diagnostic why;
    if (spurdyn_case_simulate(&c, &r, NULL, &why))
        printf("# simulation failed: %s\n", why.message);
    spurdyn_study_destroy(s);
    return r;
}

static spurdyn_sim_result run(const char *const *sets, bool shooting, double steady_tol)
{
    return run_w(sets, shooting, steady_tol, false);
}

/* With the study's own budget and settings. */
static spurdyn_sim_result run_budget(const char *const *sets, bool shooting)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    for (int i = 0; sets[i]; i++)
        spurdyn_study_assign(s, sets[i], NULL);
    spurdyn_study_config cfg;
    spurdyn_study_resolve(s, &cfg, NULL);
    spurdyn_case c = cfg.base;
    c.sim.shooting = shooting;
    spurdyn_sim_result r;
    spurdyn_case_simulate(&c, &r, NULL, NULL);
    spurdyn_study_destroy(s);
    return r;
}

static double rel(double a, double b)
{
    return fabs(a - b) / fabs(b);
}

static void orbit(const char *what, const char *const *sets, int period, double tol)
{
    spurdyn_sim_result ref = run(sets, false, 1e-9), tr = run(sets, false, 1e-6),
                       sh = run(sets, true, 1e-6);
    /* a period-2 response never passes the transient's one-period test: its
     * reference is the state after the whole 50000-period budget (with the
     * orbit's multipliers <= 0.992 per 2 periods the transient is then
     * settled far below round-off) */
    ok(period == 1 ? ref.converged : ref.periods == 50000,
       "%s: the reference transient (%d periods)", what, ref.periods);
    ok(sh.shooting == SPURDYN_SHOOTING_ACCEPTED && sh.shooting_period == period &&
           sh.period_meshes == period,
       "%s: shooting accepted a period-%d orbit (Newton %d, |mu| max %.4f) %s", what,
       sh.shooting_period, sh.newton_iterations, sh.floquet_max, sh.shooting_reason);
    is_abs(rel(sh.rms_accel[0], ref.rms_accel[0]), 0.0, tol, "  its RMS against the reference");
    is_abs(rel(sh.mesh_harmonics[0], ref.mesh_harmonics[0]), 0.0, 10 * tol,
           "  its first mesh harmonic against the reference");
    ok(sh.floquet_max < 1.0, "  every non-neutral Floquet multiplier inside the unit circle");
    printf("# %s: RMS transient(1e-6) %.12g, shooting %.12g, reference %.12g; RHS %ld vs %ld\n",
           what, tr.rms_accel[0], sh.rms_accel[0], ref.rms_accel[0], tr.rhs_evaluations,
           sh.rhs_evaluations);
}

int main(void)
{
    static const char *const design[] = {NULL};
    orbit("case A, 1500 rpm", design, 1, 1e-8);
    static const char *const resonance[] = {"operation.speed_rpm=22000", NULL};
    orbit("case A near the main resonance, 22000 rpm", resonance, 1, 1e-6);
    static const char *const loss[] = {"operation.speed_rpm=20000", "operation.torque_Nm=20", NULL};
    orbit("20 N m at 20000 rpm, 40 % contact loss", loss, 1, 1e-6);
    /* principal parametric resonance (f_m near twice the mesh mode) with
     * light damping: a period-2 response */
    static const char *const p2[] = {"operation.speed_rpm=45500", "operation.torque_Nm=20",
                                     "system.mesh_damping_ratio=0.02", NULL};
    orbit("period 2 at 45500 rpm, 20 N m, zeta_m 0.02", p2, 2, 1e-6);

    /* 45500 rpm: the first attempts meet the period-1 orbit, which the
     * parametric resonance has made unstable: rejected, and said so; a later
     * attempt finds the stable period-2 orbit */
    spurdyn_sim_result two = run(p2, true, 1e-6);
    ok(two.shooting_attempts >= 2 && strstr(two.shooting_reason, "period-1 orbit is unstable"),
       "an unstable orbit is rejected and said so (%d attempts; %s)", two.shooting_attempts,
       two.shooting_reason);
    /* a run that only ever falls back keeps the transient's result bit for
     * bit: 45500 rpm with a 20-period budget, so the first attempt (at 10
     * periods, on the unstable period-1 orbit) is the only one */
    static const char *const early[] = {"operation.speed_rpm=45500", "operation.torque_Nm=20",
                                        "system.mesh_damping_ratio=0.02",
                                        "solver.max_mesh_periods=20", NULL};
    spurdyn_sim_result e_tr = run_budget(early, false), e_sh = run_budget(early, true);
    ok(e_sh.shooting == SPURDYN_SHOOTING_FELL_BACK && e_sh.shooting_attempts == 1 &&
           e_sh.rms_accel[0] == e_tr.rms_accel[0] && !e_sh.converged,
       "a fallback keeps the transient's numbers bit for bit (%s)", e_sh.shooting_reason);
    /* the transient alone (shooting off) gives what it always gave */
    spurdyn_sim_result a = run(design, false, 1e-6);
    ok(a.shooting == SPURDYN_SHOOTING_OFF && a.rms_accel[0] == 298.44601352367175,
       "the transient alone: case A RMS 298.44601352367175 bit for bit");
    /* a transient already on a period-2 orbit: case A over-relieved (24 um
     * over 5.2 mm) at 256 steps per mesh alternates between two periods
     * 1.1e-3 apart, which the one-period steady test never passes; the
     * shooting finds the state k-periodic before any Newton step and
     * accepts it once its monodromy shows it stable. (At 512 and 1024 steps
     * the response is period 1: the doubling is the step's; its RMS is
     * within 1e-3 of the fine step's.) */
    static const char *const over[] = {"relief.type=tip", "relief.amount_um=24",
                                       "relief.length_mm=5.2", NULL};
    static const char *const over_fine[] = {"relief.type=tip", "relief.amount_um=24",
                                            "relief.length_mm=5.2", "solver.steps_per_mesh=1024",
                                            NULL};
    spurdyn_sim_result p2a = run_budget(over, true), fine = run_budget(over_fine, true);
    ok(p2a.converged && p2a.shooting == SPURDYN_SHOOTING_ACCEPTED && p2a.period_meshes == 2 &&
           p2a.newton_iterations == 0 && p2a.floquet_max < 1.0 && p2a.periods < 1000 &&
           rel(p2a.rms_accel[0], fine.rms_accel[0]) < 1e-3,
       "a transient already on a stable period-2 orbit is accepted (%d periods, Floquet %.3g; "
       "RMS %.6g, 1024 steps %.6g)",
       p2a.periods, p2a.floquet_max, p2a.rms_accel[0], fine.rms_accel[0]);

    /* the one-period window: one steady period measures what a revolution does when the
     * response is periodic (shot orbit: the state repeats to ~1e-9) */
    spurdyn_sim_result rev = run_w(design, true, 1e-6, false),
                       one = run_w(design, true, 1e-6, true);
    ok(one.window * 20 == rev.window || fabs(one.window * 20 / rev.window - 1) < 1e-12,
       "one mesh period instead of 20 (window %.6g s vs %.6g s)", one.window, rev.window);
    is_abs(rel(one.rms_accel[0], rev.rms_accel[0]), 0.0, 3e-10, "  RMS over one period");
    for (int k = 0; k < 3; k++)
        is_abs(rel(one.mesh_harmonics[k], rev.mesh_harmonics[k]), 0.0, 3e-9,
               "  mesh harmonic over one period");
    is_abs(rel(one.ppdte, rev.ppdte), 0.0, 1e-9, "  PPDTE over one period");
    /* with per-tooth errors the steady period is the revolution: the same window */
    static const char *const errs[] = {"errors.profile_um=10", "errors.variation=0.5", NULL};
    spurdyn_sim_result e1 = run_w(errs, false, 1e-6, false), e2 = run_w(errs, false, 1e-6, true);
    ok(e1.rms_accel[0] == e2.rms_accel[0] && e1.window == e2.window && e1.period_meshes == 20,
       "with per-tooth errors one period is the revolution: identical results");
    return done_testing();
}
