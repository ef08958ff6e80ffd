#pragma once
// A vehicle run as fast as it goes, to the end of its data, through the `fusion` CLI (tests that
// define FUSION_CLI): `fusion launch FILE --duration LIMIT --idle 2` with the recorder writing to
// out_dir and any further `--set KEY=VALUE`. Returns the launch's log; a launch that does not end
// within the limit, or exits other than 0, fails the calling test.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <string>
#include <vector>

#include "process.hpp"

namespace fusion::test {

inline std::string launchToEnd(const std::string& file, const std::string& out_dir,
                               const std::vector<std::string>& sets = {}, int limit_s = 120) {
  std::vector<std::string> args = {FUSION_CLI,
                                   "launch",
                                   file,
                                   "--duration",
                                   std::to_string(limit_s),
                                   "--idle",
                                   "2",
                                   "--set",
                                   "components.recorder.parameters.output_dir=" + out_dir};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  Process launch(args, out_dir + ".log");
  const auto st = launch.wait(std::chrono::seconds(limit_s + 60));
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << launch.log();
  return launch.log();
}

}  // namespace fusion::test
