# One static library for everything below the CLI. The folders are modules;
# dependencies point one way: core -> geometry -> mesh -> contact -> study -> output -> cli.
spurdyn_sources = files(
  'core/status.c',
  'geometry/geometry.c',
  'mesh/stiffness.c',
  'mesh/table.c',
  'contact/contact.c',
  'study/keys.c',
  'study/study.c',
  'model/params.c',
  'model/model.c',
  'solver/integrator.c',
  'sim/simulate.c',
  'signal/signal.c',
  'nonlinear/nonlinear.c',
  'optim/optim.c',
  'studies/tolerance.c',
  'plan/plan.c',
)

spurdyn_lib_deps = [m_dep, gsl_dep, inih_dep, fftw_dep, nlopt_dep, ipopt_dep, openmp_dep]

spurdyn_lib = static_library('spurdyn', spurdyn_sources,
  include_directories : [inc, version_inc],
  dependencies : spurdyn_lib_deps)

spurdyn_dep = declare_dependency(link_with : spurdyn_lib,
  include_directories : [inc, version_inc, include_directories('.')],
  dependencies : spurdyn_lib_deps)

# The output module is the only library code that touches files.
spurdyn_output_lib = static_library('spurdyn_output', files('output/output.c'),
  include_directories : [inc, version_inc],
  dependencies : [spurdyn_dep, jansson_dep, plplot_dep])
spurdyn_output_dep = declare_dependency(link_with : spurdyn_output_lib,
  dependencies : [spurdyn_dep, jansson_dep, plplot_dep])

spurdyn_exe = executable('spurdyn',
  files('cli/main.c', 'cli/cmd_mesh.c', 'cli/cmd_simulate.c', 'cli/cmd_modes.c',
    'cli/cmd_spectrum.c', 'cli/cmd_nonlinear.c', 'cli/cmd_optimise.c',
    'cli/cmd_tolerance.c', 'cli/cmd_run.c', 'cli/points.c', 'cli/common.c'),
  include_directories : [inc, version_inc],
  dependencies : [spurdyn_output_dep, openmp_dep, mpi_dep],
  c_args : mpi_dep.found() ? ['-DSPURDYN_HAVE_MPI'] : [],
  install : true)
