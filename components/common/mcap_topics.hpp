#pragma once
// The messages of some topics of an MCAP file (a ROS 2 bag, a run.mcap, any tool's), decoded into
// the wire types their schemas name, in file order: the drivers' `source: mcap`. Opening checks,
// before any sample flows, that every topic is in the file with a type its driver reads (else a
// ConfigError naming the file's topics and their types). What the file reader cannot read (a
// file cut short, a corrupt chunk) goes to `warn` with its byte offset as it is met; the rest of
// the file is still read.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fusion/mcap/reader.hpp"

namespace fusion::components {

class McapTopics {
 public:
  /// One topic wanted: its name in the file (/imu/data) and the wire types (DDS names) accepted.
  struct Want {
    std::string topic;
    std::vector<std::string> types;
    std::string param;  // the driver parameter that names it, for the error ("topic")
  };
  /// Throws estimation::ConfigError (who: "imu.parameters.topic") when a topic is missing, of
  /// another type, or not CDR; std::runtime_error when the file is not an MCAP file.
  McapTopics(const std::string& file, std::vector<Want> wants, const std::string& who,
             std::function<void(const std::string&)> warn);
  ~McapTopics();

  struct Message {
    std::size_t want = 0;  // index into the wants
    const std::string* type = nullptr;
    const void* sample = nullptr;  // the decoded sample; nullptr when it did not decode
    uint64_t log_time = 0;
    uint64_t number = 0;  // 1-based count of this topic's messages
    uint64_t offset = 0;  // of its record (or of its chunk) in the file
  };
  /// The next message of a wanted topic; false at the end of the file (or where it is cut).
  bool next(Message* m);
  /// The wire type of want i (known from the file at construction).
  const std::string& typeOf(std::size_t i) const { return types_[i]; }
  const std::string& file() const { return file_; }
  /// "file: /imu/data message 12 (byte 4096)".
  std::string where(const Message& m) const;
  /// Chunks the reader skipped (corrupt, unknown compression): data lost.
  uint64_t chunksSkipped() const { return reader_->counts().chunks_skipped; }

 private:
  void forwardIssues();
  std::string file_;
  std::vector<Want> wants_;
  std::vector<std::string> types_;
  std::vector<uint64_t> counts_;
  std::function<void(const std::string&)> warn_;
  std::unique_ptr<mcap::Reader> reader_;
  std::vector<std::shared_ptr<void>> samples_;  // one per want, reused
  std::vector<int> channel_want_;               // channel id -> want index, -1 (not yet: -2)
  std::size_t issues_seen_ = 0;
};

}  // namespace fusion::components
