nav4d_executable(nav4d
  SOURCES main.cpp commands.cpp cmd_run.cpp cmd_simulate.cpp cmd_eval.cpp cmd_stereo.cpp cmd_plan.cpp cmd_report.cpp
  DEPS nav4d::jobs CLI11::CLI11)
