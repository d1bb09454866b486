/* Benchmark helpers: a monotonic clock and the best of repeated
 * steady-state evaluations (the least disturbed run on a shared machine). */
#ifndef SPURDYN_BENCH_TIMING_H
#define SPURDYN_BENCH_TIMING_H

#include <math.h>
#include <time.h>

#include "spurdyn/simulate.h"

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Best of reps wall times of spurdyn_simulate from static equilibrium. */
static inline double bench_best_eval(const spurdyn_model *m, const spurdyn_sim_settings *s,
                                     int reps, spurdyn_sim_result *r)
{
    double best = INFINITY;
    for (int i = 0; i < reps; i++) {
        double t0 = bench_now();
        spurdyn_simulate(m, s, NULL, r, NULL, NULL);
        best = fmin(best, bench_now() - t0);
    }
    return best;
}

#endif
