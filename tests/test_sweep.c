/* Plans (factorial, ranges, Latin hypercube), the point runner and one
 * point's evaluation. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/optim.h"
#include "spurdyn/study.h"
#include "spurdyn/sweep.h"
#include "tap.h"

static spurdyn_study *study_of(const char *text)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    if (spurdyn_study_parse(s, text, strlen(text), &d)) {
        printf("# parse: %s: %s\n", d.key, d.message);
        spurdyn_study_destroy(s);
        return NULL;
    }
    return s;
}

static void test_factorial(void)
{
    spurdyn_study *s = study_of("[sweep]\naxis1 = operation.speed_rpm\nvalues1 = 1000:500:2000, "
                                "3000\naxis2 = relief.type\nvalues2 = tip, root\n");
    spurdyn_plan *p = NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    ok(s && !spurdyn_plan_create(s, &p, &d), "a two-axis factorial plan (%s)", d.message);
    if (!p) {
        spurdyn_study_destroy(s);
        return;
    }
    /* 1000:500:2000 gives 1000, 1500, 2000 (stop included), then 3000 */
    ok(spurdyn_plan_points(p) == 8 && spurdyn_plan_axis_length(p, 0) == 4 &&
           spurdyn_plan_axis_length(p, 1) == 2,
       "4 x 2 = 8 points");
    ok(!strcmp(spurdyn_plan_value(p, 0, 0), "1000") &&
           !strcmp(spurdyn_plan_value(p, 1, 0), "1000") &&
           !strcmp(spurdyn_plan_value(p, 2, 0), "1500") &&
           !strcmp(spurdyn_plan_value(p, 7, 0), "3000"),
       "axis 1 varies slowest");
    ok(!strcmp(spurdyn_plan_value(p, 0, 1), "tip") &&
           !strcmp(spurdyn_plan_value(p, 1, 1), "root") &&
           !strcmp(spurdyn_plan_value(p, 6, 1), "tip"),
       "the last axis varies fastest");
    ok(isnan(spurdyn_plan_number(p, 0, 1)) && spurdyn_plan_number(p, 3, 0) == 1500.0,
       "numbers and words");
    spurdyn_study *c;
    spurdyn_study_copy(s, &c);
    ok(!spurdyn_plan_apply(p, 5, c, NULL) &&
           spurdyn_study_value(c, "operation.speed_rpm") == 2000 &&
           strcmp(spurdyn_study_value_text(c, "relief.type", (char[32]){0}, 32), "root") == 0,
       "apply sets point 5: 2000 rpm, root relief");
    spurdyn_study_destroy(c);
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);

    /* 0.1 steps land on 0.3 exactly as text (no 0.30000000000000004) */
    s = study_of("[sweep]\naxis1 = gear.x1\nvalues1 = 0:0.1:0.3\n");
    ok(s && !spurdyn_plan_create(s, &p, NULL) && spurdyn_plan_points(p) == 4 &&
           !strcmp(spurdyn_plan_value(p, 3, 0), "0.3"),
       "0:0.1:0.3 has 4 values ending at 0.3");
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);
    s = study_of("[sweep]\naxis1 = gear.x1\nvalues1 = -0.15:0.05:0\n");
    ok(s && !spurdyn_plan_create(s, &p, NULL) && !strcmp(spurdyn_plan_value(p, 3, 0), "0"),
       "-0.15:0.05:0 ends at 0, not at 2.8e-17");
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);
}

static void test_lhs(void)
{
    spurdyn_study *s = study_of("[sweep]\ndesign = lhs\nsamples = 50\nseed = 3\naxis1 = "
                                "relief.amount_um\nvalues1 = 0:30\naxis2 = gear.z1\nvalues2 = "
                                "18, 40\n");
    spurdyn_plan *p = NULL;
    ok(s && !spurdyn_plan_create(s, &p, NULL) && spurdyn_plan_points(p) == 50, "a 50-point LHS");
    if (!p) {
        spurdyn_study_destroy(s);
        return;
    }
    /* the Latin property: each of the 50 strata of [0, 30] holds one sample */
    int hit[50] = {0};
    bool whole = true;
    for (long i = 0; i < 50; i++) {
        double x = spurdyn_plan_number(p, i, 0);
        int k = (int)floor(x / 30.0 * 50.0);
        if (k >= 0 && k < 50)
            hit[k]++;
        double z = spurdyn_plan_number(p, i, 1);
        whole &= z == floor(z) && z >= 18 && z <= 40;
    }
    int once = 0;
    for (int k = 0; k < 50; k++)
        once += hit[k] == 1;
    /* values are rounded to 6 digits, which can move a sample across a
     * stratum edge only if it lies within 5e-6 relative of it */
    ok(once >= 48, "each stratum holds one sample (%d of 50)", once);
    ok(whole, "an integer key gets whole numbers in its span");
    spurdyn_plan *p2 = NULL;
    spurdyn_plan_create(s, &p2, NULL);
    bool same = p2 != NULL;
    for (long i = 0; same && i < 50; i++)
        same = !strcmp(spurdyn_plan_value(p, i, 0), spurdyn_plan_value(p2, i, 0));
    ok(same, "the same seed gives the same plan");
    spurdyn_plan_destroy(p2);
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);
}

static void bad(const char *text, const char *key, const char *why)
{
    spurdyn_study *s = study_of(text);
    spurdyn_plan *p = NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = s ? spurdyn_plan_create(s, &p, &d) : SPURDYN_ERR_PARSE;
    ok(st != SPURDYN_OK && !strcmp(d.key, key) && d.line > 0, "%s: rejected naming %s line %d (%s)",
       why, d.key, d.line, d.message);
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);
}

static void test_bad_plans(void)
{
    bad("[sweep]\naxis1 = gear.zz\nvalues1 = 1\n", "sweep.axis1", "an unknown key");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 20, 4\n", "sweep.values1", "a value out of range");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 20:0:30\n", "sweep.values1", "a zero step");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 30:1:20\n", "sweep.values1", "a step away from stop");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 20:30\n", "sweep.values1",
        "a factorial range without step");
    bad("[sweep]\naxis1 = gear.z1\n", "sweep.axis1", "an axis without values");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 20\naxis3 = gear.z2\nvalues3 = 40\n", "sweep.axis3",
        "a gap in the axes");
    bad("[sweep]\naxis1 = gear.z1\nvalues1 = 20\naxis2 = gear.z1\nvalues2 = 21\n", "sweep.axis2",
        "the same key twice");
    bad("[sweep]\naxis1 = study.name\nvalues1 = x\n", "sweep.axis1", "a [study] key");
    bad("[sweep]\ndesign = lhs\naxis1 = relief.type\nvalues1 = tip, root\n", "sweep.axis1",
        "words in a Latin hypercube");
    spurdyn_study *s = study_of("[study]\nname = x\n");
    spurdyn_plan *p = NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    ok(spurdyn_plan_create(s, &p, &d) != SPURDYN_OK && !strcmp(d.key, "sweep.axis1"),
       "no axis at all is an error naming sweep.axis1");
    spurdyn_study_destroy(s);
    double v[8];
    int n;
    ok(!spurdyn_list_numbers("2, 5:5:15, 40", v, 8, &n, NULL) && n == 5 && v[1] == 5 &&
           v[3] == 15 && v[4] == 40,
       "a list with a range: 2, 5, 10, 15, 40");
    ok(spurdyn_list_numbers("1:1:9", v, 8, &n, NULL) != SPURDYN_OK, "more values than room");
}

/* ---- runner ------------------------------------------------------------ */

typedef struct count_ctx {
    int evaluated[64];
    int reported[64];
    volatile sig_atomic_t *stop;
    int stop_after;
} count_ctx;

static spurdyn_status square(void *ctx, long i, double *rec)
{
    count_ctx *c = ctx;
#pragma omp atomic
    c->evaluated[i]++;
    rec[0] = (double)(i * i);
    rec[1] = -(double)i;
    if (c->stop && i == c->stop_after)
        *c->stop = 1;
    return i == 7 ? SPURDYN_ERR_NUMERIC : SPURDYN_OK;
}

static double got[64][2];
static int got_status[64];

static void collect(void *ctx, long i, const double *rec, spurdyn_status st)
{
    count_ctx *c = ctx;
    c->reported[i]++;
    got[i][0] = rec[0];
    got[i][1] = rec[1];
    got_status[i] = st;
}

static void test_runner(void)
{
    count_ctx c;
    memset(&c, 0, sizeof c);
    unsigned char skip[40] = {0};
    for (int i = 0; i < 40; i += 3)
        skip[i] = 1;
    ok(!spurdyn_points_run(40, skip, 2, square, collect, &c, 2, NULL), "40 points on 2 threads");
    bool once = true, right = true;
    for (int i = 0; i < 40; i++) {
        once &= c.evaluated[i] == (skip[i] ? 0 : 1) && c.reported[i] == c.evaluated[i];
        if (!skip[i])
            right &= got[i][0] == (double)(i * i) && got[i][1] == -(double)i;
    }
    ok(once, "each point not skipped is evaluated and reported once; skipped ones never");
    ok(right && got_status[7] == SPURDYN_ERR_NUMERIC && got_status[8] == SPURDYN_OK,
       "records and statuses reach the caller");
    /* a stop request: no point starts after it, the one running is not reported */
    volatile sig_atomic_t stop = 0;
    memset(&c, 0, sizeof c);
    c.stop = &stop;
    c.stop_after = 5;
    spurdyn_points_run(40, NULL, 2, square, collect, &c, 1, &stop);
    int evaluated = 0, reported = 0;
    for (int i = 0; i < 40; i++) {
        evaluated += c.evaluated[i];
        reported += c.reported[i];
    }
    ok(evaluated == 6 && reported == 5 && c.reported[5] == 0,
       "stop after point 5 on one thread: 6 evaluated, 5 reported (got %d, %d)", evaluated,
       reported);
}

/* ---- one point ----------------------------------------------------------- */

static void test_point(void)
{
    spurdyn_study *s;
    spurdyn_study_create(&s);
    spurdyn_study_config c;
    spurdyn_study_resolve(s, &c, NULL);
    spurdyn_point_layout L;
    spurdyn_point_layout_of(&c, true, true, &L);
    /* 8 revolutions x 20 teeth x 256 steps = 40960 samples > 2048: 1025 bins */
    ok(L.nfreq == 1025 && L.ntrace == 513 && L.length == SPURDYN_M_COUNT + 1025 + 513,
       "layout: 1025 PSD bins and 513 trace samples");
    double *rec = malloc(sizeof(double) * L.length);
    spurdyn_diagnostic why;
    spurdyn_diagnostic_clear(&why);
    ok(!spurdyn_point_simulate(&c, &L, rec, &why), "case A point (%s)", why.message);
    spurdyn_sim_result r;
    spurdyn_sim_record one_rec = {0};
    spurdyn_case one = c.base;
    one.sim.window_revolutions = c.signal_revolutions;
    spurdyn_case_simulate(&one, &r, &one_rec, NULL); /* a record: the window the point keeps */
    spurdyn_sim_record_free(&one_rec);
    /* the same simulation as spurdyn_case_simulate over the same window */
    ok(rec[SPURDYN_M_RMS1] == r.rms_accel[0] && rec[SPURDYN_M_H1] == r.mesh_harmonics[0] &&
           rec[SPURDYN_M_KD] == r.dynamic_factor,
       "metrics equal spurdyn_case_simulate's bit for bit");
    /* Parseval for the Welch PSD: its integral is the variance of the signal
     * (Hann-window leakage and segment averaging allow a few per cent) */
    double df = 256 * rec[SPURDYN_M_FM] / 2048.0, var = 0;
    for (size_t k = 1; k < L.nfreq; k++)
        var += rec[SPURDYN_M_COUNT + k] * df;
    double mean_sq = rec[SPURDYN_M_RMS1] * rec[SPURDYN_M_RMS1];
    ok(fabs(var / mean_sq - 1.0) < 0.05, "PSD integral / RMS^2 = %.4f (Parseval)", var / mean_sq);
    /* the trace is centred on the largest |a - mean|; the mean of a periodic
     * acceleration is zero (the velocity returns), so the middle sample is
     * the trace's largest |a| up to the steady-state tolerance */
    const double *t = rec + SPURDYN_M_COUNT + L.nfreq;
    double far = 0;
    for (size_t k = 0; k < L.ntrace; k++)
        far = fmax(far, fabs(t[k]));
    ok(fabs(t[L.ntrace / 2]) >= far - 1e-3 * rec[SPURDYN_M_PTP],
       "the trace's middle is its extreme: |a| %.6g of %.6g", fabs(t[L.ntrace / 2]), far);
    ok(rec[SPURDYN_M_PTP] > 0 && rec[SPURDYN_M_KURTOSIS] > 1, "peak-to-peak and kurtosis");
    free(rec);
    spurdyn_study_destroy(s);
}

/* sweep.hold_centre_distance: x2 follows x1 so that x1 + x2 stays the
 * study's (0.1 here), and the plan refuses what cannot follow. */
static void test_hold(void)
{
    spurdyn_study *s = study_of("[gear]\nx1 = 0.05\nx2 = 0.05\n[sweep]\naxis1 = gear.x1\n"
                                "values1 = -0.1, 0.3\nhold_centre_distance = true\n");
    spurdyn_plan *p = NULL;
    spurdyn_study *c = NULL;
    bool good = s && !spurdyn_plan_create(s, &p, NULL) && !spurdyn_study_copy(s, &c);
    for (long i = 0; good && i < 2; i++) {
        good = !spurdyn_plan_apply(p, i, c, NULL);
        const double x1 = spurdyn_study_value(c, "gear.x1"), x2 = spurdyn_study_value(c, "gear.x2");
        good = good && x1 == (i ? 0.3 : -0.1) && fabs(x1 + x2 - 0.1) < 1e-15;
    }
    ok(good, "hold_centre_distance: gear.x2 = 0.1 - x1 at each point");
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(c);
    spurdyn_study_destroy(s);
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    s = study_of("[sweep]\naxis1 = gear.x2\nvalues1 = 0, 0.1\nhold_centre_distance = true\n");
    p = NULL;
    ok(s && spurdyn_plan_create(s, &p, &d) && !strcmp(d.key, "sweep.hold_centre_distance"),
       "  without a gear.x1 axis (or with a gear.x2 one) it is refused (%s)", d.message);
    spurdyn_plan_destroy(p);
    spurdyn_study_destroy(s);
}

int main(void)
{
    test_hold();
    test_factorial();
    test_lhs();
    test_bad_plans();
    test_runner();
    test_point();
    return done_testing();
}
