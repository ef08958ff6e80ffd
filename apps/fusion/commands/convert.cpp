// `fusion convert IN OUT`: a run folder's CSV files to one MCAP file, or an MCAP file to a folder.
#include <fmt/core.h>

#include <memory>

#include "command.hpp"
#include "convert.hpp"

namespace fusion::cli {

Command addConvert(CLI::App& parent) {
  auto o = std::make_shared<fusion::app::ConvertOptions>();
  CLI::App* app = parent.add_subcommand(
      "convert", "a run folder's CSV files to an MCAP file, or an MCAP file to a run folder");
  app->add_option("IN", o->in, "a run folder, or an MCAP file")
      ->required()
      ->check(CLI::ExistingPath);
  app->add_option("OUT", o->out, "the MCAP file, or the folder, to write")->required();
  app->add_option("--vehicle", o->vehicle,
                  "folder -> MCAP: the topics' namespace (default: the vehicle of the folder's "
                  "launch.yaml, else run)")
      ->type_name("NAME");
  app->add_option("--compression", o->compression, "folder -> MCAP: zstd (default), lz4 or none")
      ->type_name("C")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  app->add_flag(
      "--no-ros2-view", [o](std::int64_t) { o->ros2_view = false; },
      "folder -> MCAP: without the ROS 2 standard view (/ros/...)");
  app->add_flag("--force", o->force, "replace OUT when it exists");
  app->footer(
      "Folder -> MCAP: the sensor files (imu.csv, mag.csv, gnss.csv and any file of their\n"
      "columns) become the project's messages on /<vehicle>/<file stem>, nav_<e>.csv NavState on\n"
      "/<vehicle>/<e>/nav, heading_<n>.csv Heading on /<vehicle>/<n>/heading, with the ROS 2\n"
      "view of the recorder's run.mcap; every other file (truth.csv, faults.csv, health_*.csv,\n"
      "launch.yaml, ...) is an attachment. MCAP -> folder: the project's channels become their\n"
      "sensor-log files again (nav_<source>.csv, health_<source>.csv, ...) and the attachments\n"
      "files; the ROS 2 view and the synchronizer's batches are left out, each said. A folder\n"
      "converted to MCAP and back is the same folder, byte for byte.");
  return {app, [o] {
            fmt::print("{}", fusion::app::convert(*o).format());
            return 0;
          }};
}

}  // namespace fusion::cli
