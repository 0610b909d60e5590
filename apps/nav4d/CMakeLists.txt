nav4d_executable(nav4d SOURCES main.cpp commands.cpp DEPS nav4d::core CLI11::CLI11)
