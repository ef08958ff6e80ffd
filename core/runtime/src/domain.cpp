#include "fusion/runtime/domain.hpp"

#include <cerrno>
#include <cstdlib>
#include <stdexcept>

namespace fusion::runtime {

bool parseDomainId(const std::string& text, int* domain) {
  if (text.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long d = std::strtol(text.c_str(), &end, 10);
  if (*end != '\0' || errno != 0 || d < 0 || d > kMaxDomainId) return false;
  *domain = static_cast<int>(d);
  return true;
}

std::optional<int> domainFromEnvironment() {
  const char* env = std::getenv("FUSION_DOMAIN_ID");
  if (!env) return std::nullopt;
  int d = 0;
  if (!parseDomainId(env, &d))
    throw std::invalid_argument("FUSION_DOMAIN_ID must be an integer in 0.." +
                                std::to_string(kMaxDomainId) + " (got '" + env + "')");
  return d;
}

}  // namespace fusion::runtime
