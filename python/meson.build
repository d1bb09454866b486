# The Python package: Debian's python3 with python3-dev and python3-numpy
# (and python3-pytest for its tests). Built when they are there.
pymod = import('python')
debian_py = pymod.find_installation('/usr/bin/python3', required : false, modules : ['numpy'])
if debian_py.found() and debian_py.get_variable('LDLIBRARY', '') != ''
  numpy_inc = run_command(debian_py, '-c', 'import numpy; print(numpy.get_include())',
    check : true).stdout().strip()
  spurdyn_py_ext = debian_py.extension_module('_spurdyn', '_spurdyn.c',
    include_directories : [inc, version_inc, include_directories(numpy_inc, is_system : true)],
    dependencies : [debian_py.dependency(), spurdyn_shared_dep, openmp_dep, jansson_dep],
    install_rpath : get_option('prefix') / get_option('libdir'),
    install : true)
  debian_py.install_sources('spurdyn/__init__.py', subdir : 'spurdyn')
  pytest_found = run_command(debian_py, '-c', 'import pytest', check : false).returncode() == 0
  # a sanitised library cannot be loaded into an interpreter built without
  # the sanitiser: the package's tests run in the plain builds
  if get_option('b_sanitize') != 'none'
    message('the Python package is not tested in a sanitised build')
  elif pytest_found
    py_env = environment()
    py_env.set('PYTHONPATH', meson.current_build_dir() + ':' + meson.current_source_dir())
    py_env.set('SPURDYN', spurdyn_exe.full_path())
    py_env.set('SPURDYN_SOURCE', meson.project_source_root())
    test('python', debian_py, args : ['-m', 'pytest', '-q', '-p', 'no:cacheprovider',
        meson.current_source_dir() / 'tests'],
      env : py_env, depends : [spurdyn_py_ext, spurdyn_exe], suite : 'python', timeout : 300)
  else
    warning('python3-pytest is not installed: the Python package is built but not tested')
  endif
endif
