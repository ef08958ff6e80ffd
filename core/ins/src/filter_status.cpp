#include "fusion/ins/filter_status.hpp"

namespace fusion::ins {

const char* aidName(Aid a) {
  switch (a) {
    case Aid::kGnssPosition:
      return "gnss_pos";
    case Aid::kGnssVelocity:
      return "gnss_vel";
    case Aid::kGnssPseudorange:
      return "gnss_raw_pseudorange";
    case Aid::kGnssRangeRate:
      return "gnss_raw_range_rate";
    case Aid::kMagnetometer:
      return "mag";
    case Aid::kNhc:
      return "nhc";
  }
  return "?";
}

std::string aidCountName(Aid a, AidCount c) {
  const std::string n = aidName(a);
  switch (c) {
    case AidCount::kAccepted:
      return n + "_accepted";
    case AidCount::kRejected:
      return n + "_rejected";
    case AidCount::kResets:
      return n + "_resets";
    case AidCount::kReacquiredFaded:
      return n + "_reacquired_faded";
  }
  return n;
}

const char* filterCountName(FilterCount c) {
  switch (c) {
    case FilterCount::kPredictFailed:
      return "predict_failed";
    case FilterCount::kImuRejected:
      return "imu_rejected";
    case FilterCount::kImuRejectedBackwards:
      return "imu_rejected_backwards";
    case FilterCount::kImuGaps:
      return "imu_gaps";
    case FilterCount::kImuNoiseMismatch:
      return "imu_noise_mismatch";
    case FilterCount::kMeasurementRejectedLate:
      return "measurement_rejected_late";
    case FilterCount::kMarkersSkippedTimeJump:
      return "markers_skipped_time_jump";
    case FilterCount::kMagRejectedDisturbed:
      return "mag_rejected_disturbed";
    case FilterCount::kGnssRejectedInvalid:
      return "gnss_rejected_invalid";
    case FilterCount::kGnssRejectedFrozen:
      return "gnss_rejected_frozen";
    case FilterCount::kGnssVelSkippedDelayUnknown:
      return "gnss_vel_skipped_delay_unknown";
    case FilterCount::kGnssRawEpochs:
      return "gnss_raw_epochs";
    case FilterCount::kGnssRawBelowMask:
      return "gnss_raw_below_mask";
    case FilterCount::kGnssRawClockJumps:
      return "gnss_raw_clock_jumps";
    case FilterCount::kGnssRawResets:
      return "gnss_raw_resets";
    case FilterCount::kGnssRawReacquired:
      return "gnss_raw_reacquired";
    case FilterCount::kFusionResets:
      return "fusion_resets";
    case FilterCount::kResetRejected:
      return "reset_rejected";
    case FilterCount::kResetRefusedNotAtItsTime:
      return "reset_refused_not_at_its_time";
    case FilterCount::kResetRefusedNoFusionResetMaster:
      return "reset_refused_no_fusion_reset_master";
    case FilterCount::kMasterCommandMissing:
      return "master_command_missing";
    case FilterCount::kEarlyCommandsDropped:
      return "early_commands_dropped";
    case FilterCount::kRejoinedFromMaster:
      return "rejoined_from_master";
    case FilterCount::kRejoinRefused:
      return "rejoin_refused";
    case FilterCount::kRejoinFusedTooOld:
      return "rejoin_fused_too_old";
  }
  return "?";
}

}  // namespace fusion::ins
