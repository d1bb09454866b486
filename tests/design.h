/* Test helper: a full design (geometry, table, contact, model) from study
 * overrides on top of case A. */
#ifndef SPURDYN_TEST_DESIGN_H
#define SPURDYN_TEST_DESIGN_H

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "spurdyn/simulate.h"
#include "spurdyn/study.h"

typedef struct design {
    spurdyn_study_config cfg;
    spurdyn_case c; /* cfg.base */
    spurdyn_case_model cm;
    spurdyn_geometry g; /* cm's, for short */
    spurdyn_mesh_table *table;
    spurdyn_contact *contact;
    spurdyn_model *model;
} design;

/* The resolved study of case A with the overrides (NULL-terminated list of
 * "section.key=value") and measured profile deviations (may be NULL); a bad
 * one is said as a TAP comment. */
static __attribute__((unused)) spurdyn_study_config
design_config_measured(const char *const *sets, const spurdyn_measured_profiles *m)
{
    spurdyn_study *s;
    spurdyn_diagnostic d;
    spurdyn_study_create(&s);
    for (int i = 0; sets[i]; i++)
        if (spurdyn_study_assign(s, sets[i], &d))
            printf("# bad override %s: %s\n", sets[i], d.message);
    spurdyn_study_set_measured(s, m);
    spurdyn_study_config c;
    if (spurdyn_study_resolve(s, &c, &d))
        printf("# resolve failed: %s\n", d.message);
    spurdyn_study_destroy(s);
    return c;
}

/* The same without measured deviations. */
static __attribute__((unused)) spurdyn_study_config design_config(const char *const *sets)
{
    return design_config_measured(sets, NULL);
}

/* NULL-terminated list of "section.key=value", and the table of
 * mesh.model = fe (may be NULL). Returns 0 on success. */
static __attribute__((unused)) int design_make_fe(design *d, const char *const *sets,
                                                  const spurdyn_fe_stiffness *fe)
{
    memset(d, 0, sizeof *d);
    spurdyn_study *s;
    spurdyn_diagnostic diag;
    spurdyn_study_create(&s);
    for (int i = 0; sets && sets[i]; i++)
        if (spurdyn_study_assign(s, sets[i], &diag)) {
            printf("# bad override %s: %s\n", sets[i], diag.message);
            spurdyn_study_destroy(s);
            return -1;
        }
    spurdyn_study_set_fe_stiffness(s, fe);
    int rc = spurdyn_study_resolve(s, &d->cfg, &diag) ||
             spurdyn_case_build(&d->cfg.base, NULL, NULL, &d->cm, &diag);
    if (rc)
        printf("# design failed: %s: %s\n", diag.key, diag.message);
    d->c = d->cfg.base;
    d->g = d->cm.geometry;
    d->table = d->cm.table;
    d->contact = d->cm.contact;
    d->model = d->cm.model;
    spurdyn_study_destroy(s);
    return rc;
}

/* The same without a finite-element table. */
static __attribute__((unused)) int design_make(design *d, const char *const *sets)
{
    return design_make_fe(d, sets, NULL);
}

static __attribute__((unused)) void design_free(design *d)
{
    spurdyn_case_model_free(&d->cm);
}

#endif
