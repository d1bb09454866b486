/* A program as a user writes it against the installed library: case A's
 * steady state from the public API, its RMS printed with every digit. */
#include <spurdyn/case.h>
#include <spurdyn/study.h>
#include <stdio.h>

int main(void)
{
    spurdyn_study *s;
    if (spurdyn_study_create(&s))
        return 1;
    spurdyn_study_config c;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    spurdyn_status st = spurdyn_study_resolve(s, &c, &d);
    spurdyn_study_destroy(s);
    if (st) {
        fprintf(stderr, "%s: %s\n", d.key, d.message);
        return 1;
    }
    spurdyn_sim_result r;
    if ((st = spurdyn_case_simulate(&c.base, &r, NULL, &d))) {
        fprintf(stderr, "%s\n", d.message);
        return 1;
    }
    printf("%.17g\n", r.rms_accel[0]);
    return 0;
}
