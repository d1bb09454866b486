/* Internal to src/study: a study's values, shared by parsing (study.c)
 * and resolving (resolve.c). */
#ifndef SPURDYN_STUDY_INTERNAL_H
#define SPURDYN_STUDY_INTERNAL_H

#include <stdbool.h>

#include "keys.h"
#include "spurdyn/study.h"

typedef struct study_value {
    double num;
    int choice; /* index into choices; -1 for a number in a REAL_OR_CHOICE key */
    char text[SPURDYN_LIST_MAX + 1]; /* TEXT and LIST values */
} study_value;

struct spurdyn_study {
    study_value v[SPURDYN_KEY_COUNT];
    bool is_explicit[SPURDYN_KEY_COUNT];
    int line[SPURDYN_KEY_COUNT];
    const spurdyn_measured_profiles *measured; /* errors.measured_file's curves, borrowed */
    const spurdyn_fe_stiffness *fe;            /* mesh.model = fe's table, borrowed */
};

#endif
