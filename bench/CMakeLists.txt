# Accuracy and speed programs; built in CI, never gating pass/fail.
nav4d_executable(walk_accuracy SOURCES walk_accuracy.cpp DEPS nav4d::io nav4d::sim nav4d::eval)
