#pragma once
// Where a receiver's bytes come from: a file (a log, read to its end), a serial device (a
// receiver on USB or a UART: raw 8N1 at `baud`; unplugged, it is reopened every second with a
// warning, and the stream goes on when it is back), or a TCP server (a receiver's or str2str's
// port; reconnected the same way). Used by the gnss driver's sources ubx, rtcm3 and nmea.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace fusion::components {

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  /// Up to n bytes, waiting at most timeout_ms: the count read (> 0), 0 when none came (a live
  /// source: ask again), -1 at the end (a file's).
  virtual long read(uint8_t* buf, std::size_t n, int timeout_ms) = 0;
  /// "file X", "device X", "tcp host:port", for messages.
  virtual std::string where() const = 0;
  virtual bool live() const = 0;
  /// Times the source was lost and found again (live sources).
  virtual uint64_t reconnects() const { return 0; }
};

using SourceLog = std::function<void(bool warning, const std::string& text)>;

/// Throws std::runtime_error naming the file when it cannot be opened.
std::unique_ptr<ByteSource> openFileSource(const std::string& path);
/// A serial device: opened now if it is there (else warned, and tried again at every read).
/// Throws std::invalid_argument for a baud rate termios has no constant for.
std::unique_ptr<ByteSource> openSerialSource(const std::string& device, int baud, SourceLog log);
/// A TCP server "host:port" (connected now if it answers, else warned and tried again).
std::unique_ptr<ByteSource> openTcpSource(const std::string& host_port, SourceLog log);

}  // namespace fusion::components
