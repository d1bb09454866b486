/* The C side of bench/bench_python.py: case A with a tip relief of 0, 0.2,
 * ... 19.8 um (100 designs), each resolved from its study, built and
 * simulated as a user's program does (spurdyn_study_resolve and
 * spurdyn_case_simulate in a loop), and the same 100 resolved and run
 * through spurdyn_case_run_many in groups of 16 (the vector lanes), on one
 * thread. Prints the milliseconds per design of each, best of three, and
 * the sum of the RMS values (the Python side checks it gets the same). */
#include <stdio.h>
#include <stdlib.h>

#include "spurdyn/case.h"
#include "spurdyn/study.h"
#include "timing.h"

enum { N = 100, GROUP = 16 };

int main(void)
{
    static spurdyn_study_config cfg[N];
    spurdyn_study *studies[N];
    for (int i = 0; i < N; i++) {
        char amount[32];
        snprintf(amount, sizeof amount, "%.17g", 0.2 * i);
        if (spurdyn_study_create(&studies[i]) ||
            spurdyn_study_set(studies[i], "relief.type", "tip", 0, NULL) ||
            spurdyn_study_set(studies[i], "relief.amount_um", amount, 0, NULL))
            return 1;
    }
    double loop = 1e9, many = 1e9, sum_loop = 0.0, sum_many = 0.0;
    static spurdyn_case_run runs[N];
    for (int rep = 0; rep < 3; rep++) {
        double t0 = bench_now();
        sum_loop = 0.0;
        for (int i = 0; i < N; i++) {
            spurdyn_sim_result r;
            if (spurdyn_study_resolve(studies[i], &cfg[i], NULL) ||
                spurdyn_case_simulate(&cfg[i].base, &r, NULL, NULL))
                return 1;
            sum_loop += r.rms_accel[0];
        }
        double t1 = bench_now();
        for (int i = 0; i < N; i++) {
            if (spurdyn_study_resolve(studies[i], &cfg[i], NULL))
                return 1;
            runs[i] = (spurdyn_case_run){.c = &cfg[i].base};
        }
        for (int k = 0; k < N; k += GROUP)
            if (spurdyn_case_run_many(runs + k, N - k < GROUP ? N - k : GROUP, 0))
                return 1;
        double t2 = bench_now();
        sum_many = 0.0;
        for (int i = 0; i < N; i++)
            sum_many += runs[i].result.rms_accel[0];
        loop = t1 - t0 < loop ? t1 - t0 : loop;
        many = t2 - t1 < many ? t2 - t1 : many;
    }
    printf("loop_ms_per_design %.6f\nmany_ms_per_design %.6f\nsum_rms_loop %.17g\n"
           "sum_rms_many %.17g\n",
           1e3 * loop / N, 1e3 * many / N, sum_loop, sum_many);
    for (int i = 0; i < N; i++)
        spurdyn_study_destroy(studies[i]);
    return 0;
}
