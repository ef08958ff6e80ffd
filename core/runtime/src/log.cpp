#include "fusion/runtime/log.hpp"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <mutex>
#include <stdexcept>

namespace fusion::runtime {
namespace {

LogLevel initialLevel() {
  const char* env = std::getenv("FUSION_LOG_LEVEL");
  if (!env) return LogLevel::kInfo;
  try {
    return parseLogLevel(env);
  } catch (const std::exception&) {
    return LogLevel::kInfo;
  }
}

std::atomic<int>& levelStore() {
  static std::atomic<int> level{static_cast<int>(initialLevel())};
  return level;
}

const char* levelName(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug:
      return "DEBUG";
    case LogLevel::kInfo:
      return "INFO ";
    case LogLevel::kWarn:
      return "WARN ";
    case LogLevel::kError:
      return "ERROR";
  }
  return "?";
}

struct Observers {
  std::mutex mutex;  // held while observers run: removal waits for a running one
  std::map<int, LogObserver> list;
  int next = 1;
};
Observers& observers() {
  static Observers o;
  return o;
}
thread_local bool in_observer = false;

}  // namespace

int addLogObserver(LogObserver observer) {
  auto& o = observers();
  std::lock_guard<std::mutex> lock(o.mutex);
  o.list[o.next] = std::move(observer);
  return o.next++;
}

void removeLogObserver(int handle) {
  auto& o = observers();
  std::lock_guard<std::mutex> lock(o.mutex);
  o.list.erase(handle);
}

LogLevel parseLogLevel(const std::string& s) {
  if (s == "debug") return LogLevel::kDebug;
  if (s == "info") return LogLevel::kInfo;
  if (s == "warn") return LogLevel::kWarn;
  if (s == "error") return LogLevel::kError;
  throw std::invalid_argument("log level must be debug, info, warn or error (got '" + s + "')");
}

void setLogLevel(LogLevel level) {
  levelStore() = static_cast<int>(level);
}
LogLevel logLevel() {
  return static_cast<LogLevel>(levelStore().load());
}

void Logger::write(LogLevel level, const std::string& message) const {
  static std::mutex mutex;
  const auto now = std::chrono::system_clock::now();
  const auto t = std::chrono::system_clock::to_time_t(now);
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
  {
    std::lock_guard<std::mutex> lock(mutex);
    std::fprintf(stderr, "%s.%03dZ %s [%s] %s\n", stamp, static_cast<int>(ms), levelName(level),
                 tag_.c_str(), message.c_str());
    std::fflush(stderr);
  }
  if (level < LogLevel::kWarn || in_observer) return;
  auto& o = observers();
  std::lock_guard<std::mutex> lock(o.mutex);
  in_observer = true;
  for (const auto& [h, f] : o.list)
    f(level, tag_, message);
  in_observer = false;
}

}  // namespace fusion::runtime
