/* Fuzz target for the finite-element stiffness table's reader (libFuzzer
 * entry point; tests/fuzz/replay.c runs the corpus with any compiler).
 * Oracles besides the sanitizers: a table the reader accepts has its hash
 * and torque, at least 5 rows; and the mesh table built from it on case A
 * either refuses it (another geometry, a path not covered) or gives a
 * finite, positive pair stiffness along the path. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "spurdyn/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text)
        return 0;
    memcpy(text, data, size);
    text[size] = '\0'; /* the reader takes a string, as the program gives it */
    spurdyn_fe_stiffness *f = NULL;
    spurdyn_diagnostic d;
    spurdyn_diagnostic_clear(&d);
    if (spurdyn_fe_stiffness_parse(text, &f, &d) == SPURDYN_OK) {
        if (!f || strlen(spurdyn_fe_stiffness_hash(f)) != 16 ||
            !(spurdyn_fe_stiffness_torque(f) > 0.0) || spurdyn_fe_stiffness_points(f) < 5)
            abort();
        spurdyn_gear_params p;
        spurdyn_gear_params_defaults(&p);
        spurdyn_geometry g;
        spurdyn_geometry_compute(&p, &g, NULL);
        spurdyn_mesh_params mp;
        spurdyn_mesh_params_defaults(&mp);
        mp.model = SPURDYN_STIFFNESS_FE;
        mp.fe = f;
        spurdyn_mesh_table *t = NULL;
        if (spurdyn_mesh_table_create(&g, &mp, &t, NULL) == SPURDYN_OK) {
            for (int i = 0; i <= 64; i++) {
                double k = spurdyn_mesh_table_pair(t, g.roll_A + g.path_length * i / 64.0);
                if (!(isfinite(k) && k >= 0.0))
                    abort();
            }
            spurdyn_mesh_table_destroy(t);
        }
    } else if (f) {
        abort(); /* a refusal hands nothing back */
    }
    spurdyn_fe_stiffness_free(f);
    free(text);
    return 0;
}
