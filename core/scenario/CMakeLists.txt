# fusion::scenario — the scenario YAML of a simulation (fusion::sim), loaded and checked with every
# problem located (FILE:LINE:COL, the runtime's LaunchError). Apart from fusion::runtime, so that a
# runtime user does not link the simulator; the drivers and the recorder link it.
find_package(yaml-cpp REQUIRED)
fusion_library(
  NAME scenario
  SOURCES src/scenario.cpp
  PUBLIC_DEPS fusion::sim fusion::runtime
  PRIVATE_DEPS yaml-cpp)
