#pragma once
// A whole file as a string (bytes as they are): for comparing run folders and reading outputs.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fusion::test {

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace fusion::test
