# fusion::sim — scenario trajectories and simulated sensors (IMU, magnetometer, GNSS). Pure:
# Eigen, fusion::nav and fusion::sensors; the scenario YAML is read by fusion::scenario.
fusion_library(
  NAME sim
  SOURCES src/trajectory.cpp src/sensor_sim.cpp
  PUBLIC_DEPS fusion::nav fusion::sensors Eigen3::Eigen)
