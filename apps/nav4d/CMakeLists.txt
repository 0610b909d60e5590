nav4d_executable(nav4d
  SOURCES main.cpp commands.cpp cmd_run.cpp cmd_simulate.cpp cmd_eval.cpp cmd_stereo.cpp cmd_plan.cpp cmd_report.cpp cmd_magmap.cpp
  DEPS nav4d::jobs CLI11::CLI11)
# The installed tool keeps the link-time library paths (HDF5's serial folder) as its RUNPATH.
set_target_properties(nav4d PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON)
install(TARGETS nav4d RUNTIME DESTINATION bin)
