version_conf = configuration_data()
version_conf.set_quoted('SPURDYN_VERSION_STRING', meson.project_version())
ver = meson.project_version().split('.')
version_conf.set('SPURDYN_VERSION_MAJOR', ver[0])
version_conf.set('SPURDYN_VERSION_MINOR', ver[1])
version_conf.set('SPURDYN_VERSION_PATCH', ver[2])
version_h = configure_file(input : 'version.h.in', output : 'version.h',
  configuration : version_conf)
version_inc = include_directories('..')  # build/include for the generated spurdyn/version.h

install_headers('case.h', 'contact.h', 'geometry.h', 'mesh.h', 'model.h', 'nonlinear.h',
  'optim.h', 'output.h', 'signal.h', 'simulate.h', 'solver.h', 'status.h', 'study.h', 'sweep.h',
  'tolerance.h', version_h, subdir : 'spurdyn')
