/* Benchmark: building case A's model for 2000 designs that differ only in
 * their tip-relief amount, each lending the first design's stiffness table
 * (as the optimiser's evaluations and simulate_many's groups do): the
 * microseconds per build. */
#include <stdio.h>

#include "spurdyn/case.h"
#include "spurdyn/study.h"
#include "timing.h"

int main(void)
{
    spurdyn_study *s;
    spurdyn_study_config c;
    spurdyn_case_model like;
    if (spurdyn_study_create(&s) || spurdyn_study_assign(s, "relief.type=tip", NULL) ||
        spurdyn_study_resolve(s, &c, NULL) || spurdyn_case_build(&c.base, NULL, NULL, &like, NULL))
        return 1;
    enum { N = 2000 };
    const double t0 = bench_now();
    for (int i = 0; i < N; i++) {
        spurdyn_case cc = c.base;
        cc.relief.amount = 1e-8 * i;
        spurdyn_case_model cm;
        if (spurdyn_case_build(&cc, &c.base, &like, &cm, NULL))
            return 1;
        spurdyn_case_model_free(&cm);
    }
    printf("case A, a build with a lent stiffness table: %.1f us\n", (bench_now() - t0) / N * 1e6);
    spurdyn_case_model_free(&like);
    spurdyn_study_destroy(s);
    return 0;
}
