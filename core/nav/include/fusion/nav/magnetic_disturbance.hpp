#pragma once
// The magnetic disturbance test that every magnetometer user applies (the ins_filter's heading
// aiding, the compass, the AHRS): a sample whose field magnitude is outside absolute bounds, or
// whose magnitude or inclination is off the undisturbed field's reference by more than a
// tolerance, is disturbed (a new hard iron, a ferrous load, a current) and must not correct the
// heading. The reference is given (a known site, the alignment's mean field) or learnt as the
// mean of the first samples tested: a count of them, or those within a duration of the first.
#include <cstdint>
#include <limits>

namespace fusion::nav {

struct MagneticDisturbanceConfig {
  // Absolute bounds on the field magnitude, in the samples' unit (e.g. uT).
  double min_field = 0, max_field = std::numeric_limits<double>::infinity();
  // Magnitude off the reference by more than this fraction of it: disturbed (infinity: no test).
  double magnitude_tolerance_fraction = std::numeric_limits<double>::infinity();
  // Inclination off the reference's by more than this: disturbed (infinity: no test).
  double inclination_tolerance_rad = std::numeric_limits<double>::infinity();
  // Learning without a given reference: the mean of the first learn_samples samples (> 0), or
  // of the samples until learn_duration_s after the first (learn_samples 0).
  int learn_samples = 50;
  double learn_duration_s = 0;
};

enum class MagneticVerdict {
  kLearning,   // no reference yet: the sample went into it (the reference may now be set)
  kDisturbed,  // magnitude or inclination off the reference
  kClean,
};

class MagneticDisturbance {
 public:
  explicit MagneticDisturbance(const MagneticDisturbanceConfig& c = {}) : cfg_(c) {}

  /// The absolute bounds alone (a sample out of them is disturbed before any heading is made).
  bool inBounds(double field) const { return field >= cfg_.min_field && field <= cfg_.max_field; }

  /// A given reference. Without a magnitude test (tolerance infinite) its field is not used.
  void setReference(double field, double inclination_rad);
  bool hasReference() const { return have_reference_; }
  double referenceField() const { return field_; }
  double referenceInclinationRad() const { return inclination_; }

  /// One sample's magnitude and inclination (down positive), at t_ns.
  MagneticVerdict test(int64_t t_ns, double field, double inclination_rad);
  /// The same with the inclination as the field's down and horizontal components (horizontal
  /// >= 0): the inclination's arc tangent is taken only while learning, the test compares
  /// tangents.
  MagneticVerdict test(int64_t t_ns, double field, double down, double horizontal);

  /// Forgets the reference and the learning (a restart).
  void reset();

  const MagneticDisturbanceConfig& config() const { return cfg_; }

 private:
  bool magnitudeOff(double field) const;  // off the reference by more than its tolerance
  MagneticDisturbanceConfig cfg_;
  bool have_reference_ = false;
  double field_ = 0, inclination_ = 0;
  double sum_field_ = 0, sum_inclination_ = 0;
  // The inclination's bounds as tangents (down > tan_high_ horizontal: too steep), each only when
  // inside (-90, 90) deg.
  double tan_low_ = 0, tan_high_ = 0;
  bool test_low_ = false, test_high_ = false;
  int n_ = 0;
  int64_t learn_start_ns_ = -1;
};

}  // namespace fusion::nav
