include(GoogleTest)

# Real public data (../shared/data by default). Tests that need it skip with a message if absent.
set(NAV4D_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the public datasets")

function(nav4d_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  nav4d_executable(${name} SOURCES ${ARG_SOURCES} DEPS ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    NAV4D_DATA_DIR_DEFAULT="${NAV4D_DATA_DIR}"
    NAV4D_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/docs/examples"
    NAV4D_CLI_PATH="$<$<TARGET_EXISTS:nav4d>:$<TARGET_FILE:nav4d>>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

nav4d_test(test_core SOURCES core/test_parse.cpp core/test_atomic_file.cpp core/test_frames.cpp
           core/test_memory.cpp core/test_parallel.cpp core/test_statistics.cpp
           DEPS nav4d::core)
nav4d_test(test_spacetime
  SOURCES spacetime/test_metric.cpp spacetime/test_lorentz.cpp spacetime/test_rotation4.cpp
          spacetime/test_translation4.cpp spacetime/test_spacetime_pose.cpp
  DEPS nav4d::spacetime)
if(TARGET nav4d)
  nav4d_test(test_cli SOURCES cli/test_cli.cpp DEPS nav4d::core nlohmann_json::nlohmann_json)
  add_dependencies(test_cli nav4d)
endif()
nav4d_test(test_geo SOURCES geo/test_geodesy.cpp DEPS nav4d::geo)
nav4d_test(test_gnss SOURCES gnss/test_gnss.cpp DEPS nav4d::gnss nav4d::io nav4d::sim nav4d::eval)
nav4d_test(test_imu
  SOURCES imu/test_ins_filter.cpp imu/test_stationary_detector.cpp imu/test_positioner4d.cpp imu/test_pose4d.cpp
          imu/test_streaming_run.cpp
  DEPS nav4d::imu nav4d::sim nav4d::io nav4d::eval)
nav4d_test(test_sim SOURCES sim/test_walk_simulator.cpp sim/test_motion_simulator.cpp DEPS nav4d::sim)
# hdf5: the tests write small BROAD trials (support/broad_file.hpp).
nav4d_test(test_io SOURCES io/test_recording_io.cpp io/test_trajectory_io.cpp DEPS nav4d::io nav4d::sim hdf5::hdf5)
nav4d_test(test_fuzz_findings SOURCES fuzz/test_fuzz_findings.cpp DEPS nav4d::io nav4d::stereo nav4d::planning hdf5::hdf5)
nav4d_test(test_indoor SOURCES indoor/test_indoor.cpp DEPS nav4d::indoor)
nav4d_test(test_eval SOURCES eval/test_trajectory_metrics.cpp eval/test_run_scorer.cpp DEPS nav4d::eval)
nav4d_test(test_real_data SOURCES real/test_real_positioning.cpp DEPS nav4d::jobs)
nav4d_test(test_image SOURCES image/test_png.cpp DEPS nav4d::image opencv_imgcodecs PNG::PNG)
nav4d_test(test_stereo SOURCES stereo/test_stereo.cpp DEPS nav4d::stereo nav4d::sim opencv_imgcodecs)
# The matcher's private stages against their scalar definitions (src/stereo/sgm/*.hpp).
nav4d_test(test_sgm_stages SOURCES stereo/test_sgm_stages.cpp DEPS nav4d::stereo)
target_include_directories(test_sgm_stages PRIVATE ${PROJECT_SOURCE_DIR}/src/stereo)
# The exactness tests once more on the kernels a CPU without AVX-512 runs (where this one has it).
add_test(NAME Matcher.ExactWithoutAvx512
         COMMAND test_stereo --gtest_filter=Matcher.EqualsThePlain*:Matcher.BandsEqualThePlain*:Matcher.PureShift*)
set_tests_properties(Matcher.ExactWithoutAvx512 PROPERTIES ENVIRONMENT NAV4D_NO_AVX512=1 TIMEOUT 900)
# And with the portable Hamming costs (where the CPU has AVX2).
add_test(NAME Matcher.ExactPortableCosts
         COMMAND test_stereo --gtest_filter=Matcher.EqualsThePlain*:Matcher.BandsEqualThePlain*:Matcher.PureShift*)
set_tests_properties(Matcher.ExactPortableCosts PROPERTIES ENVIRONMENT NAV4D_NO_AVX2=1 TIMEOUT 900)
nav4d_test(test_planning SOURCES planning/test_planner.cpp DEPS nav4d::planning)
if(TARGET nav4d)
  nav4d_test(test_viz SOURCES viz/test_viz.cpp DEPS nav4d::viz opencv_imgcodecs)
  target_include_directories(test_viz PRIVATE ${OpenCV_INCLUDE_DIRS})
  add_dependencies(test_viz nav4d)
endif()
nav4d_test(test_vio SOURCES vio/test_vio.cpp vio/test_time_offset.cpp DEPS nav4d::jobs)
nav4d_test(test_perception SOURCES perception/test_perceiver.cpp perception/test_region_tracker.cpp
           DEPS nav4d::perception nav4d::sim)
# The region tracker is private to the module: its test reads src/perception/region_tracker.hpp.
target_include_directories(test_perception PRIVATE ${PROJECT_SOURCE_DIR}/src)
nav4d_test(test_runfolder SOURCES runfolder/test_run_summary.cpp DEPS nav4d::jobs)

# The Python module: pytest per file, and the examples as a user runs them (PYTHONPATH=build/python).
if(NAV4D_WITH_PYTHON)
  set(nav4d_python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "NAV4D_DATA_DIR=${NAV4D_DATA_DIR}"
                       "NAV4D_CLI=$<$<TARGET_EXISTS:nav4d>:$<TARGET_FILE:nav4d>>" "MPLBACKEND=Agg")
  file(GLOB nav4d_pytests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(t IN LISTS nav4d_pytests)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME Python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${name} ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(Python.${name} PROPERTIES ENVIRONMENT "${nav4d_python_env}" TIMEOUT 900)
  endforeach()
  # cmake --install puts a package Debian's python3 imports (here into a scratch prefix).
  set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install-check)
  add_test(NAME Python.install
           COMMAND bash -c "rm -rf '${prefix}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --prefix '${prefix}' >/dev/null && cd / && PYTHONPATH='${prefix}/${NAV4D_PYTHON_INSTALL_DIR}' '${Python3_EXECUTABLE}' -c 'import nav4d, sys; assert nav4d.__file__.startswith(sys.argv[1]), nav4d.__file__; print(nav4d.run(duration_s=10.0, perception=False)[\"summary\"][\"samples\"])' '${prefix}' && '${prefix}/bin/nav4d' --version")
  set_tests_properties(Python.install PROPERTIES TIMEOUT 300)
  foreach(example run_and_plot match_pair plan_around_obstacles)
    add_test(NAME Python.example.${example}
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${example}.py
                     --out ${CMAKE_CURRENT_BINARY_DIR}/example-${example}.png)
    set_tests_properties(Python.example.${example} PROPERTIES ENVIRONMENT "${nav4d_python_env}" TIMEOUT 900
                         SKIP_RETURN_CODE 77)
  endforeach()
endif()
