#pragma once
// Running gnuplot (Debian gnuplot-nox) on a script file: the one plotting route of `fusion report`
// and `fusion allan`.
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fusion::app {

inline bool haveGnuplot() {
  return std::system("gnuplot --version > /dev/null 2>&1") == 0;
}

/// The terminal every plot uses (PNG through cairo, underscores printed as they are).
inline const char* gnuplotTerminal() {
  return "set terminal pngcairo size 1000,700 font 'sans,10' noenhanced\n";
}

/// Runs the script, its messages into log; false when gnuplot failed.
inline bool runGnuplot(const std::filesystem::path& script, const std::filesystem::path& log) {
  const std::string cmd = "gnuplot '" + script.string() + "' > '" + log.string() + "' 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace fusion::app
