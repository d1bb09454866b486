/* ISO 1328-1 tolerances and grades; the profile-error Monte Carlo. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/study.h"
#include "spurdyn/tolerance.h"
#include "tap.h"

static void iso_table(void)
{
    /* ISO 1328-1:1995 and 2013 tolerances as three public implementations
     * tabulate them: m = 3 mm, d = 81 mm (z = 27), grades 3..11:
     * f_fa, f_Ha, F_a, f_pt (1995) and f_faT, f_HaT, F_aT, f_pT (2013) [um] */
    static const double table[9][8] = {
        {3.0, 2.5, 3.9, 2.9, 3.3, 2.6, 4.2, 3.1}, {4.3, 3.5, 5.5, 4.1, 4.7, 3.7, 6.0, 4.4},
        {6.0, 5.0, 8.0, 6.0, 6.5, 5.5, 8.5, 6.5}, {8.5, 7.0, 11, 8.5, 9.5, 7.5, 12, 9.0},
        {12, 10, 16, 12, 13, 11, 17, 13},         {17, 14, 22, 17, 19, 15, 24, 18},
        {24, 20, 31, 23, 27, 21, 34, 25},         {34, 28, 44, 33, 38, 30, 48, 36},
        {49, 40, 63, 47, 53, 42, 68, 50},
    };
    static const spurdyn_iso1328_quantity qs[4] = {SPURDYN_ISO1328_F_FALPHA,
                                                   SPURDYN_ISO1328_F_HALPHA,
                                                   SPURDYN_ISO1328_F_ALPHA, SPURDYN_ISO1328_F_PT};
    int wrong = 0, total = 0;
    for (int g = 3; g <= 11; g++)
        for (int c = 0; c < 8; c++) {
            spurdyn_iso1328_edition ed = c < 4 ? SPURDYN_ISO1328_1995 : SPURDYN_ISO1328_2013;
            double t = spurdyn_iso1328_tolerance(ed, qs[c % 4], g, 3.0, 81.0);
            total++;
            if (fabs(t - table[g - 3][c]) > 1e-9) {
                wrong++;
                note("grade %d column %d: %.2f, table %.2f", g, c, t, table[g - 3][c]);
            }
        }
    ok(wrong == 0,
       "ISO 1328-1 (1995 and 2013) for m = 3 mm, d = 81 mm reproduces the %d values "
       "of the literature table (%d differ)",
       total, wrong);
    ok(spurdyn_iso1328_class(SPURDYN_ISO1328_2013, SPURDYN_ISO1328_F_FALPHA, 10.0, 3, 81) == 7 &&
           spurdyn_iso1328_class(SPURDYN_ISO1328_2013, SPURDYN_ISO1328_F_FALPHA, 9.5, 3, 81) == 6,
       "a profile-form error of 10 um is grade 7 (13 um), 9.5 um grade 6 (2013)");
    /* the per-tooth error of eq. 9 is a pitch deviation: the table's f_pT
     * column gives 9.0 um for class 6 and 13 um for class 7 */
    ok(SPURDYN_TOOTH_ERROR_QUANTITY == SPURDYN_ISO1328_F_PT &&
           spurdyn_iso1328_class(SPURDYN_ISO1328_2013, SPURDYN_TOOTH_ERROR_QUANTITY, 9.0, 3, 81) ==
               6 &&
           spurdyn_iso1328_class(SPURDYN_ISO1328_2013, SPURDYN_TOOTH_ERROR_QUANTITY, 10.0, 3, 81) ==
               7,
       "the per-tooth error maps to f_pt: 9.0 um is class 6, 10 um class 7 (2013)");
    double tol[4] = {2, 5, 10, 20}, q[4] = {10, 20, 40, 80};
    is_rel(spurdyn_tolerance_limit(tol, q, 4, 30), 7.5, 1e-15,
           "the largest tolerance under a target interpolates between the levels");
    ok(isnan(spurdyn_tolerance_limit(tol, q, 4, 5)) &&
           spurdyn_tolerance_limit(tol, q, 4, 100) == 20,
       "below the first level: none; above the last: the last");
}

static spurdyn_case base_case(void)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    spurdyn_study_assign(s, "errors.variation=0.6", NULL);
    spurdyn_study_config c;
    spurdyn_study_resolve(s, &c, NULL);
    spurdyn_study_destroy(s);
    return c.base;
}

static void monte_carlo(void)
{
    spurdyn_case c = base_case();
    /* the per-draw mean of 20 tooth errors e_i = [1 - d (1 - l)] e has mean
     * (1 - d/2) e = 7 um and standard deviation d e / sqrt(12 * 20) */
    const double mu = 7.0, sigma = 0.6 * 10.0 / sqrt(12.0 * 20.0);
    int N[3] = {25, 100, 400};
    double err[3];
    bool within = true;
    spurdyn_mc_stats st;
    const double e10[1] = {10e-6};
    c.errors.seed = 1000;
    for (int i = 0; i < 3; i++) {
        spurdyn_tolerance_mc(&c, e10, 1, false, N[i], 0.9, 0, &st, NULL, NULL);
        err[i] = fabs(st.mean[SPURDYN_MC_TOOTH_ERROR] - mu);
        within = within && err[i] <= 4 * sigma / sqrt(N[i]) && st.failed == 0;
        note("N = %d: mean %.4f um (error %.4f, 4 sigma/sqrt(N) = %.4f), RMS mean %.3f q90 %.3f",
             N[i], st.mean[SPURDYN_MC_TOOTH_ERROR], err[i], 4 * sigma / sqrt(N[i]),
             st.mean[SPURDYN_MC_RMS], st.quantile[SPURDYN_MC_RMS]);
    }
    ok(within, "Monte Carlo mean of a known quantity within 4 sigma / sqrt(N) for N = 25, 100, "
               "400 (the 1/sqrt(N) rate)");
    is_rel(st.std[SPURDYN_MC_TOOTH_ERROR], sigma, 0.2, "and its spread d e / sqrt(12 z1)");
    ok(st.quantile[SPURDYN_MC_RMS] >= st.mean[SPURDYN_MC_RMS] &&
           st.max[SPURDYN_MC_RMS] >= st.quantile[SPURDYN_MC_RMS],
       "90 %% quantile of the RMS between its mean and its maximum");
    spurdyn_mc_stats a, b;
    c.errors.seed = 77;
    spurdyn_tolerance_mc(&c, e10, 1, false, 16, 0.9, 1, &a, NULL, NULL);
    spurdyn_tolerance_mc(&c, e10, 1, false, 16, 0.9, 2, &b, NULL, NULL);
    ok(!memcmp(&a, &b, sizeof a), "1 and 2 threads give identical statistics");
    /* conditions x levels: each level's statistics as its own run's */
    const double levels[2] = {5e-6, 10e-6};
    spurdyn_mc_stats four[4], one;
    spurdyn_tolerance_mc(&c, levels, 2, true, 12, 0.9, 0, four, NULL, NULL);
    bool same = true;
    for (int k = 0; k < 4; k++) {
        spurdyn_case p = c;
        if (k < 2) /* healthy: a run without the pit */
            spurdyn_tolerance_mc(&p, levels + k, 1, false, 12, 0.9, 0, &one, NULL, NULL);
        else { /* pitted: the second condition of a one-level run */
            spurdyn_mc_stats two[2];
            spurdyn_tolerance_mc(&p, levels + k - 2, 1, true, 12, 0.9, 0, two, NULL, NULL);
            one = two[1];
        }
        same = same && !memcmp(&one, &four[k], sizeof one);
    }
    ok(same, "2 conditions x 2 levels: each block's statistics equal its own run's");
}

/* Counts progress calls and stops after the first (ctx: calls, done). */
static int stop_at_first(void *ctx, const spurdyn_progress *p)
{
    long *seen = ctx;
    seen[0]++;
    seen[1] = p->done;
    return 1;
}

static void progress_and_stop(void)
{
    spurdyn_case c = base_case();
    const double e[2] = {5e-6, 10e-6};
    spurdyn_mc_stats st[2];
    long seen[2] = {0, 0};
    /* one thread: the groups of 16 in turn; the first group's report stops */
    spurdyn_status r = spurdyn_tolerance_mc(&c, e, 2, false, 40, 0.9, 1, st, stop_at_first, seen);
    ok(r == SPURDYN_ERR_INTERRUPTED && seen[0] == 1 && seen[1] == 16,
       "progress after each group of draws (16 of 80 done); a non-zero return stops the "
       "study (%s, %ld call)",
       spurdyn_status_name(r), seen[0]);
}

int main(void)
{
    iso_table();
    monte_carlo();
    progress_and_stop();
    return done_testing();
}
