/* spurdyn modes: natural frequencies of the linearised model. */
#include <math.h>
#include <stdlib.h>

#include "commands.h"
#include "common.h"
#include "spurdyn/output.h"

static int run_modes(const cli_options *opt, spurdyn_study *study)
{
    cli_design d;
    int rc = cli_design_build(opt, study, &d);
    if (rc) {
        cli_design_free(&d);
        return rc;
    }
    spurdyn_modes md;
    spurdyn_model_info info;
    spurdyn_model_info_get(d.m.model, &info);
    if (spurdyn_model_modes(d.m.model, &md)) {
        fprintf(stderr, "spurdyn: error: the eigen-solution failed\n");
        cli_design_free(&d);
        return EXIT_RUNTIME;
    }
    rc = EXIT_OK;
    if (opt->json) {
        rc = cli_print_text(spurdyn_modes_report_json(&d.cfg.base, d.m.model, &md));
    } else {
        printf("spurdyn modes: %s, linearised at the mean mesh stiffness %.4e N/m\n"
               "(rigid-body rotation removed; shapes mass-normalised)\n\n",
               d.cfg.base.name, info.mean_stiffness);
        printf("  mode  frequency [Hz]  mesh energy share   critical pinion speed [rpm]\n");
        for (int i = 0; i < md.n; i++)
            printf("  %4d  %14.2f  %17.3f   %12.0f\n", i + 1, md.frequency_hz[i],
                   md.mesh_energy_share[i],
                   md.frequency_hz[i] * 60.0 / d.m.geometry.params.teeth[0]);
        printf("\n(critical speed: where the mesh frequency z1 n / 60 meets the mode)\n");
    }
    cli_design_free(&d);
    return rc;
}

const cli_command cli_command_modes = {
    .name = "modes",
    .summary = "natural frequencies and mode shapes of the linearised model",
    .description =
        "Linearises the six-DOF model at the mean mesh stiffness and solves the generalised\n"
        "eigenproblem K x = w^2 M x (GSL). Reports the five elastic modes (the rigid-body\n"
        "rotation removed), each mode's share of strain energy in the mesh deflection, and the\n"
        "pinion speed at which the mesh frequency excites it.\n"
        "JSON keys: frequencies_hz (ascending), mesh_energy_share, mode_shapes_mass_normalised.",
    .extra = NULL,
    .run = run_modes,
};
