// `fusion mcap info FILE`: what an MCAP file holds (channels, schemas, counts, time span, chunks,
// compression), and every part of it that cannot be read, by byte offset.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "fusion/mcap/summary.hpp"
#include "fusion/runtime/component.hpp"

namespace fusion::cli {

Command addMcap(CLI::App& parent) {
  auto file = std::make_shared<std::string>();
  CLI::App* app = parent.add_subcommand("mcap", "inspect MCAP files (ROS 2 bags, run.mcap)");
  app->require_subcommand(1);
  CLI::App* info = app->add_subcommand(
      "info", "channels, schemas, message counts, time span, chunks and compression of a file");
  info->add_option("FILE", *file, "an MCAP file")->required()->check(CLI::ExistingFile);
  info->footer(
      "Reads the whole file (any MCAP: chunked or not, zstd, lz4 or uncompressed, with or\n"
      "without indexes and summary) and prints its profile, structure, time span, chunks and\n"
      "compression, and per channel its topic, message count, mean rate and schema. What cannot\n"
      "be read (a file cut short, a chunk whose CRC does not match, an unknown compression) is a\n"
      "`problem:` line with its byte offset, and the exit code is 3.");
  return {info, [file] {
            const auto s = fusion::mcap::summarize(*file);
            fmt::print("{}", fusion::mcap::formatSummary(s));
            for (const auto& i : s.issues)
              fmt::print(stderr, "problem: {}: byte {}: {}\n", *file, i.offset, i.what);
            return s.issues.empty() ? 0 : fusion::runtime::kExitProblems;
          }};
}

}  // namespace fusion::cli
