/* Benchmark of the lane-batched evaluation:
 * steady-state designs per second of case A (healthy, 1500 rpm, 100 N m)
 * for the scalar path, 4 lanes (AVX2) and 8 lanes (AVX-512), on 1 and 2
 * threads (one engine per thread), for the default settings and with the
 * one-period window and shooting. The designs are a tolerance-like family:
 * tip relief 0 .. 18.9 um in 0.3 um steps (the 64 designs four times over,
 * so that 16 groups keep 2 threads balanced), healthy (no profile errors:
 * every design's steady period is one mesh period).
 * Each line is the best of REPS runs in one process (ratios, not absolute
 * times, are the point on a shared machine); every batch result is
 * checked equal to the scalar one. Prints a table; with the argument
 * "default" or "shooting", of those settings only. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "design.h"
#include "spurdyn/simulate.h"
#include "timing.h"

enum { N = 256, FAMILY = 64, GROUP = 16, REPS = 5 };

typedef struct family {
    design d[N];
    const spurdyn_model *m[N];
} family;

/* Designs per second with `lanes` on `threads`; the results into out. The
 * designs go in groups of GROUP to the threads' engines as the study
 * runners deal them (spurdyn_points_run_grouped): dynamically, so that a
 * thread with the slower designs does not hold the other up. */
static double rate(const family *f, const spurdyn_sim_settings *s, int lanes, int threads,
                   spurdyn_sim_result *out, const char **kernel)
{
    double best = INFINITY;
    for (int rep = 0; rep < REPS; rep++) {
        double t0 = bench_now();
        int failed = 0;
#pragma omp parallel num_threads(threads) reduction(+ : failed)
        {
            spurdyn_batch *b;
            if (spurdyn_batch_create(s, lanes, &b)) {
                failed++;
            } else {
                *kernel = spurdyn_batch_kernel(b);
#pragma omp for schedule(dynamic)
                for (int g = 0; g < N / GROUP; g++)
                    spurdyn_batch_simulate(b, GROUP, f->m + g * GROUP, out + g * GROUP, NULL, NULL);
                spurdyn_batch_destroy(b);
            }
        }
        if (failed)
            return NAN;
        best = fmin(best, bench_now() - t0);
    }
    return N / best;
}

int main(int argc, char **argv)
{
    /* "default" or "shooting": that variant alone */
    const int only = argc < 2                           ? -1
                     : strcmp(argv[1], "default") == 0  ? 0
                     : strcmp(argv[1], "shooting") == 0 ? 2
                                                        : -1;
    static family f;
    for (int i = 0; i < N; i++) {
        char amount[64];
        snprintf(amount, sizeof amount, "relief.amount_um=%.1f", 0.3 * (i % FAMILY));
        if (design_make(&f.d[i], (const char *const[]){"relief.type=tip", amount, NULL}))
            return 1;
        f.m[i] = f.d[i].model;
    }
    struct {
        const char *name;
        bool one_period, shooting;
    } variants[] = {{"default (transient, revolution window)", false, false},
                    {"one-period window", true, false},
                    {"shooting + one-period window", true, true}};
    printf("spurdyn batch benchmark: case A, 1500 rpm, 100 N m, %d designs (tip relief 0..%.1f "
           "um, %d times) in groups of %d, RK4 256 steps per mesh, best of %d\n",
           N, 0.3 * (FAMILY - 1), N / FAMILY, GROUP, REPS);
    printf("%-40s %-8s %7s %7s %12s %9s %s\n", "settings", "kernel", "lanes", "threads",
           "designs/s", "vs scalar", "results");
    static spurdyn_sim_result ref[N], res[N];
    for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
        if (only >= 0 && (int)v != only)
            continue;
        spurdyn_sim_settings s = f.d[0].c.sim;
        s.one_period_window = variants[v].one_period;
        s.shooting = variants[v].shooting;
        const char *kernel = "";
        const double scalar1 = rate(&f, &s, 1, 1, ref, &kernel);
        const int lanes[] = {1, 4, 8};
        for (int li = 0; li < 3; li++)
            for (int threads = 1; threads <= 2; threads++) {
                double r = li == 0 && threads == 1 ? scalar1
                                                   : rate(&f, &s, lanes[li], threads, res, &kernel);
                int same = 1;
                if (!(li == 0 && threads == 1))
                    for (int i = 0; i < N; i++)
                        same &= memcmp(&res[i], &ref[i], sizeof res[i]) == 0;
                if (isnan(r)) {
                    printf("%-40s %-8s %7d %7d %12s\n", variants[v].name, "-", lanes[li], threads,
                           "unsupported");
                    continue;
                }
                printf("%-40s %-8s %7d %7d %12.0f %8.2fx %s\n", variants[v].name,
                       kernel + (strncmp(kernel, "spurdyn_lanes_", 14) ? 0 : 14), lanes[li],
                       threads, r, r / scalar1, same ? "= scalar" : "DIFFER");
            }
    }
    printf("targets: >= 3000 designs/s on one core, >= 6000 on 2 cores, results equal "
           "to the scalar path within 1e-12\n");
    for (int i = 0; i < N; i++)
        design_free(&f.d[i]);
    return 0;
}
