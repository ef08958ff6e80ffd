#pragma once
// The DDS domain a process joins: the launch file's `domain`, a command's --domain, or the
// environment's FUSION_DOMAIN_ID (the test harness gives every test process its own). The
// environment is read here and nowhere else.
#include <optional>
#include <string>

namespace fusion::runtime {

/// Fast DDS maps domain d to UDP ports 7400 + 250 d + ...: 232 is the last below 65535.
constexpr int kMaxDomainId = 232;

/// True when `text` is a whole decimal integer in 0..kMaxDomainId; `domain` gets it.
bool parseDomainId(const std::string& text, int* domain);

/// FUSION_DOMAIN_ID, or nullopt when it is unset. Throws std::invalid_argument, naming the
/// variable and its value, when it is not an integer in 0..kMaxDomainId.
std::optional<int> domainFromEnvironment();

}  // namespace fusion::runtime
