# fusion::estimation — pure estimation maths on Eigen. No DDS, no YAML, no I/O.
fusion_library(
  NAME estimation
  SOURCES src/status.cpp src/least_squares.cpp src/rls.cpp src/steady_state.cpp
          src/estimate_fusion.cpp src/rts_smoother.cpp src/digital_filters.cpp
          src/consistency.cpp
  PUBLIC_DEPS Eigen3::Eigen)
