#pragma once
// A parameter file the drivers read (calibration_file, noise_file): its header stamp and the
// write that fails loudly. Shared by `fusion calibrate` and `fusion allan`.
#include <string>

namespace fusion::app {

/// The current UTC time as 2026-12-25T09:00:00Z, for a file's header comment.
std::string stamp();
/// Writes `text` to `out`; throws std::runtime_error when it cannot.
void writeFile(const std::string& out, const std::string& text);

}  // namespace fusion::app
