#include "imu_noise.hpp"

namespace fusion::components {

using runtime::ParamSpec;

std::vector<ParamSpec> imuNoiseParams(const std::string& note) {
  auto d = [&](const char* what) { return std::string(what) + note; };
  return {
      ParamSpec::Double("gyro_noise_density_dps_rthz", 0.005)
          .range(1e-9, 10)
          .withUnit("deg/s/sqrt(Hz)")
          .doc(d("angle random walk N_g")),
      ParamSpec::Double("accel_noise_density_mps2_rthz", 0.0006)
          .range(1e-9, 10)
          .withUnit("m/s^2/sqrt(Hz)")
          .doc(d("velocity random walk N_a")),
      ParamSpec::Double("gyro_bias_random_walk_dps_per_s_rthz", 1e-5)
          .range(0, 10)
          .doc(d("gyro bias random walk K_g")),
      ParamSpec::Double("accel_bias_random_walk_mps2_per_s_rthz", 1e-5)
          .range(0, 10)
          .doc(d("accelerometer bias random walk K_a")),
      ParamSpec::Double("gyro_bias_instability_dps", 0.002)
          .range(0, 10)
          .doc(d("Gauss-Markov gyro bias sigma (0 = none)")),
      ParamSpec::Double("accel_bias_instability_mps2", 0.001)
          .range(0, 10)
          .doc(d("Gauss-Markov accelerometer bias sigma")),
      ParamSpec::Double("bias_tau_s", 300)
          .range(1, 1e6)
          .withUnit("s")
          .doc(d("Gauss-Markov correlation time")),
  };
}

const std::vector<const char*>& imuNoiseParamNames() {
  static const std::vector<const char*> names = {"gyro_noise_density_dps_rthz",
                                                 "accel_noise_density_mps2_rthz",
                                                 "gyro_bias_random_walk_dps_per_s_rthz",
                                                 "accel_bias_random_walk_mps2_per_s_rthz",
                                                 "gyro_bias_instability_dps",
                                                 "accel_bias_instability_mps2",
                                                 "bias_tau_s"};
  return names;
}

nav::InsNoise imuNoise(const std::function<double(const char*)>& value) {
  constexpr double kDeg = nav::kDegToRad;
  nav::InsNoise n;
  n.gyro_noise_density = value("gyro_noise_density_dps_rthz") * kDeg;
  n.accel_noise_density = value("accel_noise_density_mps2_rthz");
  n.gyro_bias_random_walk = value("gyro_bias_random_walk_dps_per_s_rthz") * kDeg;
  n.accel_bias_random_walk = value("accel_bias_random_walk_mps2_per_s_rthz");
  n.gyro_bias_sigma = value("gyro_bias_instability_dps") * kDeg;
  n.accel_bias_sigma = value("accel_bias_instability_mps2");
  n.gyro_bias_tau_s = n.gyro_bias_sigma > 0 ? value("bias_tau_s") : 0;
  n.accel_bias_tau_s = n.accel_bias_sigma > 0 ? value("bias_tau_s") : 0;
  return n;
}

}  // namespace fusion::components
