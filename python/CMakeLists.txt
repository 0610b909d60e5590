# The Python module `nav4d` (docs/python.md): the package folder build/python/nav4d holds the
# extension _nav4d and the pure-Python files, so PYTHONPATH=build/python imports it from the build.
set(NAV4D_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/nav4d)
pybind11_add_module(nav4d_python MODULE NO_EXTRAS
  src/module.cpp src/spacetime.cpp src/imu.cpp src/io.cpp src/stereo.cpp src/planning.cpp src/run.cpp)
set_target_properties(nav4d_python PROPERTIES OUTPUT_NAME _nav4d LIBRARY_OUTPUT_DIRECTORY ${NAV4D_PYTHON_PACKAGE_DIR})
target_compile_features(nav4d_python PRIVATE cxx_std_20)
target_link_libraries(nav4d_python PRIVATE nav4d::jobs nav4d_warnings)

set(nav4d_python_files __init__.py __init__.pyi spacetime.pyi imu.pyi io.pyi sim.pyi stereo.pyi planning.pyi py.typed)
foreach(f IN LISTS nav4d_python_files)
  configure_file(nav4d/${f} ${NAV4D_PYTHON_PACKAGE_DIR}/${f} COPYONLY)
  list(APPEND nav4d_python_installed nav4d/${f})
endforeach()
install(TARGETS nav4d_python LIBRARY DESTINATION ${NAV4D_PYTHON_INSTALL_DIR}/nav4d)
install(FILES ${nav4d_python_installed} DESTINATION ${NAV4D_PYTHON_INSTALL_DIR}/nav4d)
