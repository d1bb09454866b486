project('spurdyn', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : [
    'c_std=c17',
    'warning_level=3',
    'buildtype=release',
    'b_ndebug=if-release',
  ])

cc = meson.get_compiler('c')

extra_warnings = cc.get_supported_arguments([
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wundef',
  '-Wdouble-promotion', '-Wformat=2', '-Wvla', '-Wno-unused-parameter',
])
add_project_arguments(extra_warnings, language : 'c')
# POSIX 2008 + XSI: mkdtemp, fsync, M_PI.
add_project_arguments('-D_XOPEN_SOURCE=700', language : 'c')

m_dep = cc.find_library('m', required : true)
gsl_dep = dependency('gsl')
nlopt_dep = dependency('nlopt')
ipopt_dep = dependency('ipopt')
fftw_dep = dependency('fftw3')
inih_dep = dependency('inih')
jansson_dep = dependency('jansson')
plplot_dep = dependency('plplot')
openmp_dep = dependency('openmp')
# Optional: spread sweep, table and Monte Carlo points across MPI ranks.
mpi_dep = dependency('mpi', language : 'c', required : get_option('mpi'))

inc = include_directories('include')

subdir('include/spurdyn')
subdir('src')
# The finite-element tool that mesh.model = fe runs when a geometry's table
# is missing (the installed command looks for it here).
fe_tool_dir = get_option('datadir') / 'spurdyn' / 'tools'
install_data('tools/fe_reference.py', 'tools/spurdyn_tool.py', install_dir : fe_tool_dir)
install_data('tools/fe/ccx.py', 'tools/fe/geometry.py', 'tools/fe/model.py', 'tools/fe/plot.py',
  install_dir : fe_tool_dir / 'fe')
subdir('python')
subdir('tests')
subdir('bench')
