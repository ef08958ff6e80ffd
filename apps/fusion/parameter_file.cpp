#include "parameter_file.hpp"

#include <ctime>
#include <fstream>
#include <stdexcept>

namespace fusion::app {

std::string stamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

void writeFile(const std::string& out, const std::string& text) {
  std::ofstream f(out);
  if (!f) throw std::runtime_error(out + ": cannot write");
  f << text;
}

}  // namespace fusion::app
