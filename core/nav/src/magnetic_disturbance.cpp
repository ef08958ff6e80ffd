#include "fusion/nav/magnetic_disturbance.hpp"

#include <cmath>

#include "fusion/nav/rotation.hpp"

namespace fusion::nav {

void MagneticDisturbance::setReference(double field, double inclination_rad) {
  field_ = field;
  inclination_ = inclination_rad;
  have_reference_ = true;
  const double tol = cfg_.inclination_tolerance_rad;
  const double low = inclination_rad - tol, high = inclination_rad + tol;
  test_low_ = std::isfinite(tol) && low > -kPi / 2;
  test_high_ = std::isfinite(tol) && high < kPi / 2;
  tan_low_ = test_low_ ? std::tan(low) : 0;
  tan_high_ = test_high_ ? std::tan(high) : 0;
}

MagneticVerdict MagneticDisturbance::test(int64_t t_ns, double field, double down,
                                          double horizontal) {
  if (!have_reference_) return test(t_ns, field, std::atan2(down, horizontal));
  const bool inclination =
      (test_high_ && down > tan_high_ * horizontal) || (test_low_ && down < tan_low_ * horizontal);
  return magnitudeOff(field) || inclination ? MagneticVerdict::kDisturbed : MagneticVerdict::kClean;
}

bool MagneticDisturbance::magnitudeOff(double field) const {
  return std::isfinite(cfg_.magnitude_tolerance_fraction) &&
         std::abs(field - field_) > cfg_.magnitude_tolerance_fraction * field_;
}

void MagneticDisturbance::reset() {
  have_reference_ = false;
  field_ = inclination_ = sum_field_ = sum_inclination_ = 0;
  n_ = 0;
  learn_start_ns_ = -1;
}

MagneticVerdict MagneticDisturbance::test(int64_t t_ns, double field, double inclination_rad) {
  if (!have_reference_) {
    if (learn_start_ns_ < 0) learn_start_ns_ = t_ns;
    sum_field_ += field;
    sum_inclination_ += inclination_rad;
    ++n_;
    const bool done = cfg_.learn_samples > 0 ? n_ == cfg_.learn_samples
                                             : static_cast<double>(t_ns - learn_start_ns_) * 1e-9 >=
                                                   cfg_.learn_duration_s;
    if (done) setReference(sum_field_ / n_, sum_inclination_ / n_);
    return MagneticVerdict::kLearning;
  }
  const bool inclination =
      std::isfinite(cfg_.inclination_tolerance_rad) &&
      std::abs(inclination_rad - inclination_) > cfg_.inclination_tolerance_rad;
  if (magnitudeOff(field) || inclination) return MagneticVerdict::kDisturbed;
  return MagneticVerdict::kClean;
}

}  // namespace fusion::nav
