# nav4d_module(<name> SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
# Declares library nav4d_<name> with alias nav4d::<name>. The dependency DAG of ARCHITECTURE.md is
# exactly what these calls link: a module can only include the headers of modules it names here.
function(nav4d_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(nav4d_${name} STATIC ${ARG_SOURCES})
  add_library(nav4d::${name} ALIAS nav4d_${name})
  target_compile_features(nav4d_${name} PUBLIC cxx_std_20)
  target_include_directories(nav4d_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(nav4d_${name} PUBLIC ${ARG_PUBLIC_DEPS} nav4d_sanitizers
                                      PRIVATE ${ARG_PRIVATE_DEPS} nav4d_warnings)
  target_compile_definitions(nav4d_${name} PUBLIC
    $<$<CONFIG:Debug>:EIGEN_INITIALIZE_MATRICES_BY_NAN>)
endfunction()

# nav4d_executable(<target> SOURCES ... DEPS ...)
function(nav4d_executable target)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_compile_features(${target} PRIVATE cxx_std_20)
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} nav4d_warnings nav4d_sanitizers)
endfunction()
