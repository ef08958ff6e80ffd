#pragma once
// The synchronizer's samples (synchronizer_samples.cpp): each input message checked once
// (core/sensors sample_check: finite, in range, valid covariance), the merge's and the checks'
// settings from the parameters, and the interpolation of one synchronized sample between two.

#include "fusion/runtime/component.hpp"
#include "fusion/sensors/sample_check.hpp"
#include "fusion/time/watermark_merge.hpp"

namespace fusion::components::synchronizer {

time::MergeConfig mergeConfig(const runtime::Params& p);
sensors::SampleLimits sampleLimits(const runtime::Params& p);

sensors::SampleVerdict check(const msg::Imu& m, const sensors::SampleLimits& l);
sensors::SampleVerdict check(const msg::MagneticField& m, const sensors::SampleLimits& l);
sensors::SampleVerdict check(const msg::GnssFix& m, const sensors::SampleLimits& l);
/// A raw epoch: at most max_satellites, and every satellite's measurement and state.
sensors::SampleVerdict check(const msg::GnssRaw& m, const sensors::SampleLimits& l);

/// The sample at fraction f from a to b: b's, with its mag field, GNSS position and velocity, IMU
/// rate and specific force linear between a's and b's (where both have them).
msg::SyncedSample interpolate(const msg::SyncedSample& a, const msg::SyncedSample& b, double f);

}  // namespace fusion::components::synchronizer
