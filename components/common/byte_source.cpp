#include "byte_source.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>

namespace fusion::components {

namespace {

class FileSource : public ByteSource {
 public:
  explicit FileSource(const std::string& path) : path_(path), fd_(::open(path.c_str(), O_RDONLY)) {
    if (fd_ < 0) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  }
  ~FileSource() override { ::close(fd_); }
  long read(uint8_t* buf, std::size_t n, int) override {
    const ssize_t r = ::read(fd_, buf, n);
    return r > 0 ? static_cast<long>(r) : -1;
  }
  std::string where() const override { return "file " + path_; }
  bool live() const override { return false; }

 private:
  std::string path_;
  int fd_;
};

// A live source that can go away: the fd is reopened at most once a second.
class LiveSource : public ByteSource {
 public:
  LiveSource(std::string what, SourceLog log) : what_(std::move(what)), log_(std::move(log)) {}
  ~LiveSource() override { closeFd(); }
  long read(uint8_t* buf, std::size_t n, int timeout_ms) override {
    if (fd_ < 0 && !tryOpen()) {
      ::usleep(static_cast<useconds_t>(std::min(timeout_ms, 200)) * 1000);
      return 0;
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r <= 0) return 0;
    const ssize_t k = ::read(fd_, buf, n);
    if (k > 0) return static_cast<long>(k);
    if (k < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    // 0 bytes after POLLIN (or an error): the device was unplugged, the peer closed.
    log_(true, what_ + " lost (" + (k == 0 ? std::string("closed") : std::strerror(errno)) +
                   "): trying to reopen it every second");
    closeFd();
    lost_ = true;
    return 0;
  }
  std::string where() const override { return what_; }
  bool live() const override { return true; }
  uint64_t reconnects() const override { return reconnects_; }

 protected:
  virtual int openFd(std::string* why) = 0;
  bool tryOpen() {
    const auto now = std::chrono::steady_clock::now();
    if (tried_ && now - last_try_ < std::chrono::seconds(1)) return false;
    tried_ = true;
    last_try_ = now;
    std::string why;
    fd_ = openFd(&why);
    if (fd_ < 0) {
      if (!warned_) log_(true, "cannot open " + what_ + ": " + why + " (trying every second)");
      warned_ = true;
      return false;
    }
    if (lost_ || warned_) {
      ++reconnects_;
      log_(false, what_ + " open again");
    }
    warned_ = lost_ = false;
    return true;
  }
  void closeFd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::string what_;
  SourceLog log_;
  int fd_ = -1;
  bool tried_ = false, warned_ = false, lost_ = false;
  uint64_t reconnects_ = 0;
  std::chrono::steady_clock::time_point last_try_;
};

speed_t baudConstant(int baud) {
  switch (baud) {
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      throw std::invalid_argument("baud " + std::to_string(baud) +
                                  " is not one of 4800, "
                                  "9600, 19200, 38400, 57600, 115200, 230400, 460800, "
                                  "921600");
  }
}

class SerialSource : public LiveSource {
 public:
  SerialSource(const std::string& device, int baud, SourceLog log)
      : LiveSource("device " + device, std::move(log)), device_(device), baud_(baudConstant(baud)) {
    tryOpen();
  }

 private:
  int openFd(std::string* why) override {
    const int fd = ::open(device_.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
      *why = std::strerror(errno);
      return -1;
    }
    termios t{};
    if (::tcgetattr(fd, &t) == 0) {  // a pseudo-terminal or a real UART: raw 8N1
      ::cfmakeraw(&t);
      ::cfsetispeed(&t, baud_);
      ::cfsetospeed(&t, baud_);
      t.c_cflag |= CLOCAL | CREAD;
      ::tcsetattr(fd, TCSANOW, &t);
    }
    return fd;
  }
  std::string device_;
  speed_t baud_;
};

class TcpSource : public LiveSource {
 public:
  TcpSource(const std::string& host_port, SourceLog log)
      : LiveSource("tcp " + host_port, std::move(log)) {
    const auto colon = host_port.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == host_port.size())
      throw std::invalid_argument("tcp: expected host:port, got '" + host_port + "'");
    host_ = host_port.substr(0, colon);
    port_ = host_port.substr(colon + 1);
    tryOpen();
  }

 private:
  int openFd(std::string* why) override {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* res = nullptr;
    if (const int e = ::getaddrinfo(host_.c_str(), port_.c_str(), &hints, &res); e != 0) {
      *why = ::gai_strerror(e);
      return -1;
    }
    int fd = -1;
    for (addrinfo* a = res; a; a = a->ai_next) {
      fd = ::socket(a->ai_family, a->ai_socktype, a->ai_protocol);
      if (fd < 0) continue;
      if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) break;
      *why = std::strerror(errno);
      ::close(fd);
      fd = -1;
    }
    ::freeaddrinfo(res);
    return fd;
  }
  std::string host_, port_;
};

}  // namespace

std::unique_ptr<ByteSource> openFileSource(const std::string& path) {
  return std::make_unique<FileSource>(path);
}
std::unique_ptr<ByteSource> openSerialSource(const std::string& device, int baud, SourceLog log) {
  return std::make_unique<SerialSource>(device, baud, std::move(log));
}
std::unique_ptr<ByteSource> openTcpSource(const std::string& host_port, SourceLog log) {
  return std::make_unique<TcpSource>(host_port, std::move(log));
}

}  // namespace fusion::components
