#pragma once
// What a local filter counts, typed: every counter of its health message named once, here. An
// aid's counts are generated from the aid's name and the outcome (gnss_pos_accepted, ...);
// the filter's own events have a name each. The host still receives names (its heartbeat is
// a map of them); nothing in the filter spells one.
#include <string>

namespace fusion::ins {

/// The measurements a local filter fuses, each with its counts.
enum class Aid {
  kGnssPosition,     // "gnss_pos": a fix's position (loosely coupled)
  kGnssVelocity,     // "gnss_vel": a fix's velocity
  kGnssPseudorange,  // "gnss_raw_pseudorange" (tightly coupled)
  kGnssRangeRate,    // "gnss_raw_range_rate"
  kMagnetometer,     // "mag": a heading from the field
  kNhc,              // "nhc": the non-holonomic constraint
};
const char* aidName(Aid a);

/// What is counted per aid.
enum class AidCount {
  kAccepted,         // fused
  kRejected,         // refused by its gate
  kResets,           // the reset rule re-centred the filter on it
  kReacquiredFaded,  // re-acquired after an outage: the covariance scaled first
};
/// "<aid>_accepted", "<aid>_rejected", "<aid>_resets", "<aid>_reacquired_faded".
std::string aidCountName(Aid a, AidCount c);

/// The filter's own events.
enum class FilterCount {
  kPredictFailed,
  kImuRejected,
  kImuRejectedBackwards,
  kImuGaps,
  kImuNoiseMismatch,
  kMeasurementRejectedLate,
  kMarkersSkippedTimeJump,
  kMagRejectedDisturbed,
  kGnssRejectedInvalid,
  kGnssRejectedFrozen,
  kGnssVelSkippedDelayUnknown,
  kGnssRawEpochs,
  kGnssRawBelowMask,
  kGnssRawClockJumps,
  kGnssRawResets,
  kGnssRawReacquired,
  kFusionResets,
  kResetRejected,
  kResetRefusedNotAtItsTime,
  kResetRefusedNoFusionResetMaster,
  kMasterCommandMissing,
  kEarlyCommandsDropped,
  kRejoinedFromMaster,
  kRejoinRefused,
  kRejoinFusedTooOld,
};
const char* filterCountName(FilterCount c);

}  // namespace fusion::ins
