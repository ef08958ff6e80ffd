#pragma once
// The self-check every example ends with: each failed check is printed, and the program's exit
// code says whether any failed (CTest runs the examples).
#include <cstdio>

namespace fusion::examples {

class Checks {
 public:
  void operator()(bool ok, const char* what) {
    if (ok) return;
    std::printf("  CHECK FAILED: %s\n", what);
    ++failures_;
  }
  /// Prints ok/FAILED and returns the exit code.
  int finish() const {
    std::printf("%s\n", failures_ ? "FAILED" : "ok");
    return failures_ ? 1 : 0;
  }

 private:
  int failures_ = 0;
};

}  // namespace fusion::examples
