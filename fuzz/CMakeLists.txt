# libFuzzer harnesses for every reader and parser (scripts/fuzz.sh builds and runs them; clang only).
# Each links only the module it fuzzes; the stereo readers are built from their one source file
# (the matcher's vector kernels are GCC-only), with OpenCV; so is the landmarks.ply reader of vio.
# The .npy reader, private to io, is fuzzed through its private header; summary.json's reader is
# built from its one source file too.
set(nav4d_fuzz_targets
  csv_log=io asl_imu=io sensor_yaml=io indoor_trace=io floor_info=io gnss=io trajectory=io broad_hdf5=io
  pfm=stereo_io middlebury_calib=stereo_io png=stereo_io scenario=planning ros_map=planning magmap=indoor geoid=geo
  landmarks_ply=vio_ply npy=io_private run_folder=run_summary)
add_custom_target(nav4d_fuzzers)
foreach(entry IN LISTS nav4d_fuzz_targets)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 module)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_features(fuzz_${name} PRIVATE cxx_std_20)
  if(module STREQUAL "stereo_io")
    target_sources(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/stereo/stereo_io.cpp)
    target_include_directories(fuzz_${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(fuzz_${name} PRIVATE nav4d::core nav4d::image opencv_core opencv_imgproc nav4d_sanitizers)
  elseif(module STREQUAL "vio_ply")
    target_sources(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/vio/landmarks_ply.cpp)
    target_include_directories(fuzz_${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
    target_link_libraries(fuzz_${name} PRIVATE nav4d::imu nav4d_sanitizers)
  elseif(module STREQUAL "run_summary")
    # summary.json's reader from its one source file (the runfolder module links the matcher).
    target_sources(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/runfolder/run_summary.cpp)
    target_link_libraries(fuzz_${name} PRIVATE nav4d::gnss nlohmann_json::nlohmann_json nav4d_sanitizers)
  elseif(module STREQUAL "io_private")
    # A reader private to io (src/io/*.hpp), fuzzed on its own.
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
    target_link_libraries(fuzz_${name} PRIVATE nav4d::io nav4d_sanitizers)
  else()
    target_link_libraries(fuzz_${name} PRIVATE nav4d::${module} nav4d_sanitizers)
  endif()
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(nav4d_fuzzers fuzz_${name})
endforeach()
