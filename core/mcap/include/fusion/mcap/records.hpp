#pragma once
// The records of an MCAP file (https://mcap.dev/spec): what the writer writes and the reader
// returns. All integers little-endian; times are nanoseconds (this project: its common time base).
#include <cstdint>
#include <map>
#include <string>

namespace fusion::mcap {

/// The 8 bytes at both ends of every MCAP file (major version '0').
constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};
/// "Chunk", "Message", ... ("opcode 0x42" for one the specification does not name).
std::string opcodeName(uint8_t op);

/// Chunk compression: the registry's names are "", "lz4" (the LZ4 frame format) and "zstd".
enum class Compression { kNone, kLz4, kZstd };
const char* toString(Compression c);
/// False for a name the registry does not define.
bool parseCompression(const std::string& name, Compression* c);

struct Schema {
  uint16_t id = 0;       // never 0 (0 = a channel without schema)
  std::string name;      // e.g. sensor_msgs/msg/Imu
  std::string encoding;  // ros2msg, ros2idl, omgidl, ...
  std::string data;      // the schema text
};

using KeyValues = std::map<std::string, std::string>;

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;             // ROS 2 name, e.g. /imu/data
  std::string message_encoding;  // cdr for ROS 2
  KeyValues metadata;            // ros2: offered_qos_profiles
};

/// One message; `data` points into the reader's buffer (valid until its next call).
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // when it was recorded (this project: the sample's time)
  uint64_t publish_time = 0;  // when it was published (this project: its stamp)
  const uint8_t* data = nullptr;
  std::size_t size = 0;
  uint64_t offset = 0;  // of its record: in the file, or (in a chunk) of the chunk record
};

struct Attachment {
  uint64_t log_time = 0, create_time = 0;
  std::string name, media_type, data;
};

struct Metadata {
  std::string name;
  KeyValues values;
};

}  // namespace fusion::mcap
