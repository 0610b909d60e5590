# One library per module; the links below are the dependency DAG of ARCHITECTURE.md.
nav4d_module(core
  SOURCES core/error.cpp core/format.cpp core/check.cpp core/frames.cpp core/atomic_file.cpp
          core/parse.cpp core/version.cpp
  PUBLIC_DEPS Eigen3::Eigen)
target_compile_definitions(nav4d_core PRIVATE NAV4D_VERSION_STRING="${PROJECT_VERSION}")

nav4d_module(spacetime
  SOURCES spacetime/metric.cpp spacetime/lorentz.cpp spacetime/rotation4.cpp
          spacetime/translation4.cpp spacetime/spacetime_pose.cpp
  PUBLIC_DEPS nav4d::core)
