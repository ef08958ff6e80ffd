// The local filter's raw GNSS aid (tightly coupled): pseudoranges and range rates with the
// receiver clock.
#include "fusion/ins/local_filter.hpp"
#include "local_filter_text.hpp"

namespace fusion::ins {

using namespace local_filter_text;  // NOLINT: the filter's message helpers

// Tightly coupled: every satellite with a pseudorange and a variance, corrected with the
// satellite's clock, TGD and the driver's modelled atmosphere, fused one by one with the receiver
// clock (core/gnss/tight_coupling). Before alignment raw epochs are not used (the alignment takes
// fixes: give the synchronizer the receiver's gnss stream too).
void LocalFilter::onGnssRaw(int64_t t, const RawEpoch& obs) {
  if (!ekf_.initialized() || !config_.use_gnss_raw) return;
  ++counter(FilterCount::kGnssRawEpochs);
  recordBegin(t);
  const gnss::TightCouplingResult r =
      gnss::fuseRanges(ekf_, obs, config_.tight_coupling, &raw_refusals_);
  recordEnd(t, false);
  counter(Aid::kGnssPseudorange, AidCount::kAccepted) += r.pseudoranges_used;
  counter(Aid::kGnssPseudorange, AidCount::kRejected) += r.pseudoranges_rejected;
  counter(Aid::kGnssRangeRate, AidCount::kAccepted) += r.range_rates_used;
  counter(Aid::kGnssRangeRate, AidCount::kRejected) += r.range_rates_rejected;
  counter(FilterCount::kGnssRawBelowMask) += r.below_mask;
  accepted_ += static_cast<uint64_t>(r.pseudoranges_used + r.range_rates_used);
  rejected_ += static_cast<uint64_t>(r.pseudoranges_rejected + r.range_rates_rejected);
  if (r.clock_started)
    host_.info(str("gnss_raw: receiver clock started at t = ", seconds(t), " s: bias ",
                   ekf_.receiverClock()(0), " m, drift ", ekf_.receiverClock()(1), " m/s"));
  if (r.clock_jump) {
    ++counter(FilterCount::kGnssRawClockJumps);
    host_.warn(str("gnss_raw: receiver clock jump at t = ", seconds(t),
                   " s: every residual agreed on one offset; clock re-started at ",
                   ekf_.receiverClock()(0), " m"));
  }
  if (r.reset) {
    ++recentred_;
    ++counter(FilterCount::kGnssRawResets);
    host_.warn(str("gnss_raw: ", config_.ekf.max_consecutive_rejections,
                   " rejections in a row at t = ", seconds(t),
                   " s: re-centred on the measurement"));
  }
  if (r.pseudoranges_used > 0) aidingHeard(t, kGnssRaw);
  for (const auto& [prn, lambda] : r.reacquired) {
    const auto n = ++counter(FilterCount::kGnssRawReacquired);
    if (n <= 10 || n % 100 == 0)
      host_.warn(
          str("gnss_raw: G", prn, " refused in ", config_.tight_coupling.refusals_to_reacquire,
              " epochs in a row while the others fit, re-acquired at t = ", seconds(t),
              " s (covariance scaled by ", lambda,
              "): the estimate had left its range (drift along what only it sees, or a "
              "receiver clock model too tight: clock_frequency_psd_m2ps3)",
              n == 10 ? "; further ones counted in gnss_raw_reacquired, every 100th logged" : ""));
  }
  nav::MeasurementResult summary;
  summary.accepted = r.pseudoranges_used > 0;
  summary.nis = r.max_nis;
  summary.dof = 1;
  status(t, summary.accepted ? 0 : 1,
         str("gnss_raw: ", r.pseudoranges_used, " pseudoranges and ", r.range_rates_used,
             " range rates fused, ", r.pseudoranges_rejected + r.range_rates_rejected,
             " rejected, ", r.below_mask, " below the mask (largest NIS ", r.max_nis, ")"),
         &summary);
}

}  // namespace fusion::ins
