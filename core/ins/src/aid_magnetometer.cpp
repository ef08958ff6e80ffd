// The local filter's magnetometer aid: a heading from the field, disturbed samples refused.
#include "fusion/ins/local_filter.hpp"

#include <cmath>

#include "fusion/nav/compass.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

void LocalFilter::onMag(int64_t t, const Vec3& m_b) {
  const double norm = m_b.norm();
  if (!m_b.allFinite() || !field_test_.inBounds(norm)) {
    ++counter(FilterCount::kMagRejectedDisturbed);
    return;
  }
  if (!ekf_.initialized()) {
    align_.addMag(t, m_b);
    return;
  }
  if (!config_.use_mag) return;
  const nav::EulerZYX e = nav::eulerFromQuaternion(ekf_.state().q_nb);
  nav::CompassSolution cs;
  const double decl = config_.declination_rad;
  if (nav::headingFromTilt({e.roll, e.pitch}, m_b, decl, cs) != estimation::Status::kOk) {
    ++counter(FilterCount::kMagRejectedDisturbed);
    return;
  }
  // Disturbance: the field's magnitude or inclination off the reference (learnt at alignment, or
  // from the first samples after it): a new hard iron, a ferrous load, a current.
  switch (field_test_.test(t, cs.field_norm, cs.inclination_rad)) {
    case nav::MagneticVerdict::kLearning:
      if (field_test_.hasReference()) logMagReference();
      return;
    case nav::MagneticVerdict::kDisturbed:
      ++counter(FilterCount::kMagRejectedDisturbed);
      return;  // not heard: a lasting disturbance is reported like a silent sensor
    case nav::MagneticVerdict::kClean:
      break;
  }
  const double ref_norm = field_test_.referenceField();
  const double ref_incl = field_test_.referenceInclinationRad();
  recordBegin(t);
  // The Jacobian's field is the reference (its inclination learnt at alignment), not the sample:
  // see InsEkf::updateMagneticHeading.
  const double ci = std::cos(ref_incl);
  const Vec3 field_n =
      ref_norm * Vec3(ci * std::cos(decl), ci * std::sin(decl), std::sin(ref_incl));
  const auto r =
      ekf_.updateMagneticHeading(cs.heading_rad, config_.mag_heading_variance_rad2, field_n);
  recordEnd(t, false);
  if (r.accepted) aidingHeard(t, kMag);
  report(t, Aid::kMagnetometer, r);
}

void LocalFilter::logMagReference() {
  host_.info(str("magnetometer reference: field ", field_test_.referenceField(), ", inclination ",
                 field_test_.referenceInclinationRad() / kDeg, " deg"));
}

}  // namespace fusion::ins
