# fusion::sensors — sensor error models (bias, scale factor, misalignment, temperature, ADC,
# noise) and their inverse, calibration. Pure: Eigen and fusion::estimation's error types.
fusion_library(NAME sensors SOURCES src/error_model.cpp src/calibration.cpp src/allan.cpp src/sample_check.cpp PUBLIC_DEPS fusion::estimation Eigen3::Eigen)
