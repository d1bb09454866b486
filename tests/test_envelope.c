/* The operating envelope of the fixed-step solver and the measures it
 * reports, checked against references outside the fixed step:
 *
 * - a convergence matrix (case A over 100 .. 22000 rpm, case B at three
 *   speeds, each without relief, with linear and with parabolic tip relief)
 *   against GSL's adaptive rk8pd at rtol 1e-10: the default settings give
 *   the RMS within 0.5 %, peak-to-peak DTE and the dynamic factor within 1 %,
 *   and converge wherever the reference does. The reference values are in
 *   tests/data/envelope_reference.csv (written by `test_envelope
 *   --write-reference`); two of them are recomputed here, so the file
 *   cannot drift from the code;
 * - the defaults' shooting and one-period window against the transient
 *   alone over whole revolutions, over the same matrix (below);
 * - the quasi-static limit: far below the first resonance the mean DTE
 *   equals the mean loaded static TE for every relief, and the DTE follows
 *   the STE away from the stiffness jumps;
 * - located extrema: K_d and PPDTE converge with the step count and agree
 *   with the adaptive reference;
 * - the step's accuracy check refines, or reports, a step that is too
 *   coarse. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "design.h"
#include "tap.h"

#define SETS(...) ((const char *const[]){__VA_ARGS__, NULL})

typedef struct point {
    const char *study; /* chaari or dias */
    double speed_rpm;
    int relief; /* 0 none, 1 linear tip 14 um, 2 parabolic tip 14 um */
} point;

static const char *const relief_names[3] = {"none", "linear", "parabolic"};

static int matrix(point *out)
{
    static const double a[] = {100, 200, 300, 500, 1000, 1500, 3000, 6000, 12000, 22000};
    static const double b[] = {200, 1500, 6000};
    int n = 0;
    for (int i = 0; i < 10; i++)
        for (int r = 0; r < 3; r++)
            out[n++] = (point){"chaari", a[i], r};
    for (int i = 0; i < 3; i++)
        for (int r = 0; r < 3; r++)
            out[n++] = (point){"dias", b[i], r};
    return n;
}

typedef struct outcome {
    int status, converged, shooting;
    double rms, ppdte, kd, mean_dte, floquet;
} outcome;

/* Simulates the point with extra overrides (NULL-terminated, may be NULL). */
static outcome run_point(const point *p, const char *const *extra)
{
    char study[64], speed[64];
    snprintf(study, sizeof study, "study.case=%s", p->study);
    snprintf(speed, sizeof speed, "operation.speed_rpm=%.17g", p->speed_rpm);
    const char *sets[16] = {study, speed};
    int n = 2;
    if (p->relief) {
        sets[n++] = "relief.type=tip";
        sets[n++] = "relief.amount_um=14";
        sets[n++] = p->relief == 2 ? "relief.shape=parabolic" : "relief.shape=linear";
    }
    for (int i = 0; extra && extra[i]; i++)
        sets[n++] = extra[i];
    sets[n] = NULL;
    outcome o = {.status = -1};
    design d;
    if (design_make(&d, sets))
        return o;
    spurdyn_sim_result r;
    o.status = spurdyn_simulate(d.model, &d.c.sim, NULL, &r, NULL, NULL);
    o.converged = r.converged;
    o.shooting = (int)r.shooting;
    o.floquet = r.floquet_max;
    o.rms = r.rms_accel[0];
    o.ppdte = r.ppdte;
    o.kd = r.dynamic_factor;
    o.mean_dte = r.mean_dte;
    design_free(&d);
    return o;
}

/* the reference measures over whole revolutions, as it was written */
static const char *const reference_sets[] = {"solver.method=adaptive", "solver.window=revolution",
                                             NULL};

static int write_reference(void)
{
    point pts[64];
    const int n = matrix(pts);
    printf("# adaptive GSL rk8pd (rtol 1e-10, atol 1e-16), located extrema; written by\n"
           "# build/tests/test_envelope --write-reference > tests/data/envelope_reference.csv\n"
           "study,speed_rpm,relief,status,converged,rms_bearing_accel,ppdte_um,"
           "dynamic_factor,mean_dte_um\n");
    for (int i = 0; i < n; i++) {
        const outcome o = run_point(&pts[i], reference_sets);
        printf("%s,%.17g,%s,%d,%d,%.17g,%.17g,%.17g,%.17g\n", pts[i].study, pts[i].speed_rpm,
               relief_names[pts[i].relief], o.status, o.converged, o.rms, o.ppdte * 1e6, o.kd,
               o.mean_dte * 1e6);
        fflush(stdout);
    }
    return 0;
}

/* The reference file's row of the point; false if absent. */
static bool reference_of(FILE *f, const point *p, outcome *o)
{
    char line[512];
    rewind(f);
    while (fgets(line, sizeof line, f)) {
        char study[32], relief[32];
        double speed, ppdte, mean;
        if (line[0] == '#' ||
            sscanf(line, "%31[^,],%lf,%31[^,],%d,%d,%lf,%lf,%lf,%lf", study, &speed, relief,
                   &o->status, &o->converged, &o->rms, &ppdte, &o->kd, &mean) != 9)
            continue;
        if (!strcmp(study, p->study) && speed == p->speed_rpm &&
            !strcmp(relief, relief_names[p->relief])) {
            o->ppdte = ppdte * 1e-6;
            o->mean_dte = mean * 1e-6;
            return true;
        }
    }
    return false;
}

static double rel(double got, double want)
{
    return fabs(got - want) / fmax(fabs(want), 1e-300);
}

static void test_matrix(const char *reference_path)
{
    FILE *f = fopen(reference_path, "r");
    if (!ok(f != NULL, "reference file %s", reference_path))
        return;
    point pts[64];
    const int n = matrix(pts);
    int failures = 0, converged = 0;
    double worst[3] = {0};
    for (int i = 0; i < n; i++) {
        outcome ref, got = run_point(&pts[i], NULL);
        if (!reference_of(f, &pts[i], &ref)) {
            ok(false, "%s %g rpm %s: no reference row", pts[i].study, pts[i].speed_rpm,
               relief_names[pts[i].relief]);
            failures++;
            continue;
        }
        const bool ref_ok = ref.status == 0 && ref.converged;
        if (!ref_ok)
            continue;
        const double e[3] = {rel(got.rms, ref.rms), rel(got.ppdte, ref.ppdte), rel(got.kd, ref.kd)};
        const bool good =
            got.status == 0 && got.converged && e[0] <= 5e-3 && e[1] <= 1e-2 && e[2] <= 1e-2;
        converged += got.status == 0 && got.converged;
        for (int k = 0; k < 3; k++)
            worst[k] = fmax(worst[k], e[k]);
        if (!good) {
            failures++;
            ok(false,
               "%s %g rpm %s: status %d converged %d, RMS %.6g (reference %.6g), PPDTE error "
               "%.3g, K_d error %.3g",
               pts[i].study, pts[i].speed_rpm, relief_names[pts[i].relief], got.status,
               got.converged, got.rms, ref.rms, e[1], e[2]);
        }
    }
    fclose(f);
    ok(failures == 0,
       "convergence matrix, %d points: default settings converge where the adaptive reference "
       "does (%d), RMS within 0.5 %% (worst %.3g), PPDTE within 1 %% (worst %.3g), K_d within "
       "1 %% (worst %.3g)",
       n, converged, worst[0], worst[1], worst[2]);
}

/* The defaults (shooting, one-period window) against the transient alone,
 * measured over whole revolutions, at every point of the matrix. The
 * transient stops when a period changes the state by less than
 * steady_tol = 1e-6 (relative): with the slowest Floquet multiplier mu of
 * the orbit it is then still about steady_tol / (1 - mu) from it (in the
 * steady test's scaled state); the shooting accepts a residual up to 0.1
 * steady_tol, so its orbit is up to a tenth of that off. The measures
 * weigh the state's error unevenly (the acceleration's RMS, extrema
 * located between steps): they must agree within ten times
 * steady_tol / (1 - mu) (mu up to 0.99 here: 1e-3), and both paths stay
 * within the matrix's envelope to the adaptive reference above. */
static void test_shooting_against_transient(void)
{
    point pts[64];
    const int n = matrix(pts);
    static const char *const transient[] = {"solver.shooting=false", "solver.window=revolution",
                                            NULL};
    int bad = 0, accepted = 0, not_needed = 0;
    double worst[3] = {0};
    for (int i = 0; i < n; i++) {
        const outcome a = run_point(&pts[i], NULL), b = run_point(&pts[i], transient);
        const double e[3] = {rel(a.rms, b.rms), rel(a.ppdte, b.ppdte), rel(a.kd, b.kd)};
        const double bound = 1e-5 / (1.0 - fmin(a.floquet, 0.999));
        accepted += a.shooting == SPURDYN_SHOOTING_ACCEPTED;
        not_needed += a.shooting == SPURDYN_SHOOTING_OFF;
        for (int k = 0; k < 3; k++)
            worst[k] = fmax(worst[k], e[k]);
        if (a.status || b.status || !a.converged || !b.converged || e[0] > bound || e[1] > bound ||
            e[2] > bound) {
            bad++;
            ok(false,
               "%s %g rpm %s: the defaults and the transient differ by more than %.3g: RMS %.9g "
               "and %.9g (%.3g), PPDTE %.3g, K_d %.3g",
               pts[i].study, pts[i].speed_rpm, relief_names[pts[i].relief], bound, a.rms, b.rms,
               e[0], e[1], e[2]);
        }
    }
    ok(bad == 0 && accepted + not_needed == n,
       "convergence matrix, %d points: the shooting's orbit (accepted %d, the transient settled "
       "first %d) agrees with the transient within 10 steady_tol / (1 - mu): RMS %.2g, PPDTE %.2g, "
       "K_d %.2g",
       n, accepted, not_needed, worst[0], worst[1], worst[2]);
}

/* Two rows of the reference file recomputed: the file is the code's. */
static void test_reference_live(const char *reference_path)
{
    FILE *f = fopen(reference_path, "r");
    if (!f)
        return;
    const point pts[2] = {{"chaari", 300, 2}, {"dias", 1500, 0}};
    for (int i = 0; i < 2; i++) {
        outcome ref, got = run_point(&pts[i], reference_sets);
        if (!reference_of(f, &pts[i], &ref))
            continue;
        ok(got.status == ref.status && got.converged == ref.converged &&
               rel(got.rms, ref.rms) < 1e-9 && rel(got.kd, ref.kd) < 1e-9,
           "the reference row %s %g rpm %s is what the adaptive method gives now (RMS %.12g, "
           "file %.12g)",
           pts[i].study, pts[i].speed_rpm, relief_names[pts[i].relief], got.rms, ref.rms);
    }
    fclose(f);
}

/* Quasi-static limit: case A's lowest mode is 546 Hz, so the mesh frequency
 * resonates with it at 1637 rpm; 30 rpm is 1.8 % of that. There the inertia
 * terms are (f_m / f_1)^2 = 3e-4 of the stiffness terms: the mean DTE is the
 * mean STE, and the DTE follows the STE but for the ringing of the modes
 * (decay time about 6 ms) after each stiffness jump. */
static void test_quasi_static(void)
{
    static const char *types[] = {"tip", "root", "tip+root"};
    static const char *shapes[] = {"linear", "parabolic"};
    static const char *gears[] = {"both", "pinion", "gear"};
    double worst_mean = 0.0, worst_wave = 0.0;
    int bad = 0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 2; b++)
            for (int c = 0; c < 3; c++) {
                char t[64], s[64], g[64];
                snprintf(t, sizeof t, "relief.type=%s", types[a]);
                snprintf(s, sizeof s, "relief.shape=%s", shapes[b]);
                snprintf(g, sizeof g, "relief.gears=%s", gears[c]);
                design d;
                if (design_make(&d,
                                SETS("operation.speed_rpm=30", "relief.amount_um=10", t, s, g))) {
                    bad++;
                    continue;
                }
                spurdyn_sim_result r;
                spurdyn_sim_record rec;
                spurdyn_sim_settings sim = d.c.sim;
                const bool wave = c == 1; /* the waveform for one gears choice of each */
                spurdyn_status st = SPURDYN_ERR_NOMEM;
                if (!wave)
                    sim.one_period_window = true; /* the mean over one steady period */
                if (!wave ||
                    !spurdyn_sim_record_alloc(&rec, spurdyn_sim_record_length(d.model, &sim)))
                    st = spurdyn_simulate(d.model, &sim, NULL, &r, wave ? &rec : NULL, NULL);
                enum { NS = 4096, NB = 32 };
                static double ste[NS];
                double pp = 0.0, mean = 0.0;
                spurdyn_ste_mesh_cycle(d.contact, d.c.torque, NS, ste, NULL, &pp);
                for (int i = 0; i < NS; i++)
                    mean += ste[i] / NS;
                const double e = fabs(r.mean_dte - mean) / mean;
                worst_mean = fmax(worst_mean, e);
                if (st || !r.converged || e > 5e-3)
                    bad++;
                if (wave && !st) {
                    /* mean DTE and STE over 32 bins of the mesh cycle, but for
                     * the bins holding a jump of the STE (a pair entering or
                     * leaving) and the bin after each */
                    spurdyn_model_info info;
                    spurdyn_model_info_get(d.model, &info);
                    double bd[NB] = {0}, bs[NB] = {0};
                    int cd[NB] = {0};
                    bool jump[NB] = {false};
                    for (size_t i = 0; i + 1 < rec.n; i++) {
                        const double x = rec.t[i] / info.mesh_period;
                        const int k = (int)((x - floor(x)) * NB) % NB;
                        bd[k] += rec.dte[i];
                        cd[k]++;
                    }
                    for (int i = 0; i < NS; i++) {
                        bs[i * NB / NS] += ste[i] / (NS / NB);
                        if (fabs(ste[(i + 1) % NS] - ste[i]) > 0.05 * pp)
                            jump[i * NB / NS] = jump[((i + 1) * NB / NS) % NB] = true;
                    }
                    for (int k = 0; k < NB; k++) {
                        const bool skip = jump[k] || jump[(k + NB - 1) % NB];
                        if (!skip && cd[k])
                            worst_wave = fmax(worst_wave, fabs(bd[k] / cd[k] - bs[k]) / pp);
                    }
                    spurdyn_sim_record_free(&rec);
                }
                design_free(&d);
            }
    ok(bad == 0 && worst_mean <= 5e-3,
       "30 rpm, every relief type x shape x gears (10 um): mean DTE = mean STE within 0.5 %% "
       "(worst %.2g)",
       worst_mean);
    ok(worst_wave <= 1e-2,
       "  the DTE follows the STE over the mesh cycle, away from the jumps, within 1 %% of the "
       "PPSTE (worst %.3g)",
       worst_wave);
}

/* Peaks located inside steps: with the step fixed (step_phase off) K_d and
 * PPDTE of case A converge with the steps, and the adaptive method's agree. */
static void test_located_extrema(void)
{
    const point a = {"chaari", 1500, 0}, b = {"chaari", 12000, 1};
    const point *pts[2] = {&a, &b};
    for (int i = 0; i < 2; i++) {
        const outcome o1 =
            run_point(pts[i], SETS("solver.step_phase_rad=off", "solver.steps_per_mesh=1024"));
        const outcome o4 =
            run_point(pts[i], SETS("solver.step_phase_rad=off", "solver.steps_per_mesh=4096"));
        const outcome oa = run_point(pts[i], reference_sets);
        ok(rel(o1.kd, o4.kd) < 5e-3 && rel(o1.ppdte, o4.ppdte) < 5e-3,
           "%g rpm %s: K_d %.6g / %.6g and PPDTE %.6g / %.6g um at 1024 / 4096 steps differ by "
           "less than 0.5 %%",
           pts[i]->speed_rpm, relief_names[pts[i]->relief], o1.kd, o4.kd, o1.ppdte * 1e6,
           o4.ppdte * 1e6);
        ok(rel(o4.kd, oa.kd) < 1e-2 && rel(o4.ppdte, oa.ppdte) < 1e-2,
           "  and agree with the adaptive method's (K_d %.6g, PPDTE %.6g um) within 1 %%", oa.kd,
           oa.ppdte * 1e6);
    }
}

static void test_step_check(void)
{
    design d;
    spurdyn_sim_result r;
    /* 1500 rpm, 256 steps: the check estimates 2.8e-4; a limit of 1e-5
     * makes it double the steps until the estimate (falling as h^4) is below */
    design_make(&d, SETS("solver.step_tol=1e-5"));
    spurdyn_status st = spurdyn_simulate(d.model, &d.c.sim, NULL, &r, NULL, NULL);
    ok(st == 0 && r.converged && r.step_refinements >= 1 && r.steps_per_mesh > 256 &&
           r.step_error <= 1e-5,
       "a step the check finds too coarse is refined: %d refinements to %d steps per mesh "
       "(estimate %.2g)",
       r.step_refinements, r.steps_per_mesh, r.step_error);
    design_free(&d);
    /* the step fixed: reported as not converged, with the reason */
    design_make(&d, SETS("solver.step_tol=1e-5", "solver.step_phase_rad=off"));
    st = spurdyn_simulate(d.model, &d.c.sim, NULL, &r, NULL, NULL);
    ok(st == 0 && !r.converged && strstr(r.reason, "fixed step too coarse") &&
           strstr(r.reason, "solver.step_phase_rad"),
       "  with the step fixed, converged = false with the reason (%s)", r.reason);
    design_free(&d);
    /* 300 rpm at 256 fixed steps (omega_max h = 1.94): 17 % off, which the
     * check sees */
    design_make(&d, SETS("operation.speed_rpm=300", "solver.step_phase_rad=off"));
    st = spurdyn_simulate(d.model, &d.c.sim, NULL, &r, NULL, NULL);
    ok(st == 0 && !r.converged && r.step_error > 3e-3,
       "300 rpm at a fixed 256 steps per mesh is not reported as converged (estimate %.2g)",
       r.step_error);
    design_free(&d);
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--write-reference"))
        return write_reference();
    const char *reference = argc > 1 ? argv[1] : "tests/data/envelope_reference.csv";
    test_quasi_static();
    test_located_extrema();
    test_step_check();
    test_reference_live(reference);
    test_matrix(reference);
    test_shooting_against_transient();
    return done_testing();
}
