#pragma once
// Logging tagged with the component (or tool) that speaks: one line per message on stderr,
//   2026-12-14T01:02:03.456Z WARN  [sensors/imu0] gyro saturated (count 3)
// Thread-safe; the level is process-wide (FUSION_LOG_LEVEL=debug|info|warn|error, or setLevel).

#include <functional>
#include <sstream>
#include <string>

namespace fusion::runtime {

enum class LogLevel { kDebug = 0, kInfo, kWarn, kError };

/// Parses "debug", "info", "warn", "error"; throws std::invalid_argument otherwise.
LogLevel parseLogLevel(const std::string& s);
void setLogLevel(LogLevel level);
LogLevel logLevel();

/// Told every warning and error this process logs, as it is logged (the live view shows them):
/// called on the logging thread after the line is written; keep it short and thread-safe. What
/// an observer logs itself is not told again.
using LogObserver =
    std::function<void(LogLevel level, const std::string& tag, const std::string& message)>;
/// Returns a handle for removeLogObserver.
int addLogObserver(LogObserver observer);
/// Once it returns, the observer is not called any more (nor running).
void removeLogObserver(int handle);

class Logger {
 public:
  explicit Logger(std::string tag = "fusion") : tag_(std::move(tag)) {}
  const std::string& tag() const { return tag_; }
  bool enabled(LogLevel level) const { return level >= logLevel(); }
  void write(LogLevel level, const std::string& message) const;

  template <typename... Args>
  void debug(const Args&... a) const {
    emit(LogLevel::kDebug, a...);
  }
  template <typename... Args>
  void info(const Args&... a) const {
    emit(LogLevel::kInfo, a...);
  }
  template <typename... Args>
  void warn(const Args&... a) const {
    emit(LogLevel::kWarn, a...);
  }
  template <typename... Args>
  void error(const Args&... a) const {
    emit(LogLevel::kError, a...);
  }

 private:
  template <typename... Args>
  void emit(LogLevel level, const Args&... a) const {
    if (!enabled(level)) return;
    std::ostringstream os;
    (os << ... << a);
    write(level, os.str());
  }
  std::string tag_;
};

}  // namespace fusion::runtime
