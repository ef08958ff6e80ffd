#pragma once
// The C++ types of the wire contract (generated from idl/fusion_msgs.idl) and their names.
// Components use these types; only the runtime sees the Fast DDS type support behind them.

#include <string>
#include <vector>

#include "fusion_msgs.h"

namespace fusion::runtime {

template <class T>
struct WireTraits;  // specialized for every type of the contract

#define FUSION_WIRE_TYPE(T)                                 \
  template <>                                               \
  struct WireTraits<::fusion::msg::T> {                     \
    static constexpr const char* name = "fusion::msg::" #T; \
  };
FUSION_WIRE_TYPE(Imu)
FUSION_WIRE_TYPE(MagneticField)
FUSION_WIRE_TYPE(GnssFix)
FUSION_WIRE_TYPE(GnssRaw)
FUSION_WIRE_TYPE(RawSensorSample)
FUSION_WIRE_TYPE(SyncedBatch)
FUSION_WIRE_TYPE(NavState)
FUSION_WIRE_TYPE(Heading)
FUSION_WIRE_TYPE(FilterHealth)
FUSION_WIRE_TYPE(FusionCommand)
FUSION_WIRE_TYPE(Heartbeat)
#undef FUSION_WIRE_TYPE

/// Names of every wire type (for validation and `fusion components`).
const std::vector<std::string>& wireTypeNames();
bool isWireType(const std::string& name);
/// One-line text of a sample of the named type (for `fusion echo`); data points to that type.
std::string formatSample(const std::string& type_name, const void* data);
/// Every wire type begins with a Header: its accessor for the named type (resolved once, then
/// called per sample without a lookup).
using HeaderAccessor = const msg::Header& (*)(const void* data);
HeaderAccessor headerAccessor(const std::string& type_name);

}  // namespace fusion::runtime
