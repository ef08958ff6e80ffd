#pragma once
// A test's own view of the DDS domain: typed writers and collecting readers on a separate
// participant, so components are tested only through their topics.

#include <chrono>
#include <deque>
#include <memory>
#include <mutex>
#include <vector>

#include "fusion/runtime/participant.hpp"
#include "fusion/runtime/wire_types.hpp"
#include "test_domain.hpp"

namespace fusion::test {

template <class T>
class Collector {
 public:
  Collector(runtime::Participant& p, const std::string& topic, runtime::QosSettings qos = {}) {
    reader_ =
        p.createReader(topic, runtime::WireTraits<T>::name, qos, [this](runtime::SampleHandle s) {
          std::lock_guard<std::mutex> lock(m_);
          samples_.push_back(*static_cast<const T*>(s.get()));
        });
  }
  std::vector<T> samples() const {
    std::lock_guard<std::mutex> lock(m_);
    return {samples_.begin(), samples_.end()};
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(m_);
    return samples_.size();
  }
  bool waitFor(std::size_t n, std::chrono::milliseconds timeout = std::chrono::seconds(10)) const {
    return runtime::waitFor([&] { return size() >= n; }, timeout);
  }
  int matched() const { return reader_->matchedWriters(); }

 private:
  mutable std::mutex m_;
  std::deque<T> samples_;
  std::unique_ptr<runtime::TopicReader> reader_;
};

template <class T>
class Injector {
 public:
  Injector(runtime::Participant& p, const std::string& topic, runtime::QosSettings qos = {})
      : writer_(p.createWriter(topic, runtime::WireTraits<T>::name, qos)) {}
  bool write(const T& s) { return writer_->write(&s); }
  /// Deletes the writer: its readers see its stream end.
  void close() { writer_->close(); }
  /// Flow control: true once every matched reader acknowledged every sample written so far.
  bool waitAcknowledged(std::chrono::milliseconds timeout) {
    return writer_->waitForAcknowledgments(
        std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count());
  }
  bool waitMatched(int n = 1, std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    return runtime::waitFor([&] { return writer_->matchedReaders() >= n; }, timeout);
  }

 private:
  std::unique_ptr<runtime::TopicWriter> writer_;
};

/// The test process's participant on its own domain, loopback transport.
inline runtime::Participant& probe() {
  static runtime::Participant p(testDomain(), runtime::TransportConfig{}, "test-probe");
  return p;
}

/// The value of a named counter in a heartbeat, or -1.
inline int64_t counterOf(const msg::Heartbeat& hb, const std::string& name) {
  for (std::size_t i = 0; i < hb.counter_names().size(); ++i)
    if (hb.counter_names()[i] == name) return hb.counter_values()[i];
  return -1;
}

}  // namespace fusion::test
