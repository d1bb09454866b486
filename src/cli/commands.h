/* The sub-commands. */
#ifndef SPURDYN_CLI_COMMANDS_H
#define SPURDYN_CLI_COMMANDS_H

#include "common.h"
#include "spurdyn/simulate.h"

extern const cli_command cli_command_mesh;
extern const cli_command cli_command_simulate;
extern const cli_command cli_command_modes;
extern const cli_command cli_command_spectrum;
extern const cli_command cli_command_poincare;
extern const cli_command cli_command_bifurcation;
extern const cli_command cli_command_lyapunov;
extern const cli_command cli_command_optimise;
extern const cli_command cli_command_tolerance;
extern const cli_command cli_command_sweep;
extern const cli_command cli_command_table;
extern const cli_command cli_command_run;

#endif
