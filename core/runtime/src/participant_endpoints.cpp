// A participant's writers and readers: Fast DDS data writers and readers behind TopicWriter and
// TopicReader, their listeners, matching and loss events.
#include "participant_impl.hpp"

namespace fusion::runtime {

using namespace participant_detail;  // NOLINT: the participant's shared Fast DDS helpers

namespace {

// What writer and reader listeners share: the matched count and the event callback.
class EndpointEvents {
 protected:
  explicit EndpointEvents(std::function<void(const TopicEvent&)> on_event)
      : on_event_(std::move(on_event)) {}
  void emit(TopicEvent::Kind k, int32_t total) {
    if (on_event_) on_event_({k, total});
  }
  void matchedChanged(int32_t current, int32_t change) {
    matched_ = current;
    emit(change > 0 ? TopicEvent::Kind::kMatched : TopicEvent::Kind::kUnmatched, current);
  }
  std::atomic<int> matched_{0};

 private:
  std::function<void(const TopicEvent&)> on_event_;
};

class WriterImpl final : public TopicWriter, public fdds::DataWriterListener, EndpointEvents {
 public:
  WriterImpl(std::shared_ptr<Participant::Impl> p, std::string topic, int depth,
             std::function<void(const TopicEvent&)> on_event)
      : EndpointEvents(std::move(on_event)),
        p_(std::move(p)),
        topic_(std::move(topic)),
        depth_(depth) {}
  ~WriterImpl() override { close(); }
  void close() override {
    std::lock_guard<std::mutex> lock(close_mutex_);
    if (!writer_) return;
    writer_->set_listener(nullptr);
    p_->publisher->delete_datawriter(writer_);
    writer_ = nullptr;
  }
  bool write(const void* sample) override {
    return writer_ && writer_->write(const_cast<void*>(sample));
  }
  Guid guid() const override {
    std::lock_guard<std::mutex> lock(close_mutex_);
    return writer_ ? toGuid(writer_->guid()) : Guid{};
  }
  // Also asked from another thread (Node::unacknowledged) than the one that writes and closes.
  // A zero-timeout query while the writer's own thread waits does not block: it is "not yet".
  bool waitForAcknowledgments(int64_t timeout_ns) override {
    std::unique_lock<std::mutex> lock(close_mutex_, std::defer_lock);
    if (timeout_ns > 0)
      lock.lock();
    else if (!lock.try_lock())
      return false;
    if (!writer_) return true;
    const eprosima::fastrtps::Duration_t d(static_cast<int32_t>(timeout_ns / 1000000000),
                                           static_cast<uint32_t>(timeout_ns % 1000000000));
    return writer_->wait_for_acknowledgments(d) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
  }
  int matchedReaders() const override { return matched_.load(); }
  const std::string& topic() const override { return topic_; }
  int historyDepth() const override { return depth_; }

  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    matchedChanged(s.current_count, s.current_count_change);
  }
  void on_offered_deadline_missed(fdds::DataWriter*,
                                  const fdds::OfferedDeadlineMissedStatus& s) override {
    emit(TopicEvent::Kind::kDeadlineMissed, s.total_count);
  }
  void on_liveliness_lost(fdds::DataWriter*, const fdds::LivelinessLostStatus& s) override {
    emit(TopicEvent::Kind::kLivelinessLost, s.total_count);
  }
  fdds::DataWriter* writer_ = nullptr;

 private:
  mutable std::mutex close_mutex_;
  std::shared_ptr<Participant::Impl> p_;
  std::string topic_;
  int depth_;
};

class ReaderImpl final : public TopicReader, public fdds::DataReaderListener, EndpointEvents {
 public:
  ReaderImpl(std::shared_ptr<Participant::Impl> p, std::string topic, std::string type,
             std::function<void(SampleHandle)> on_sample,
             std::function<void(const TopicEvent&)> on_event, ReaderFlow flow)
      : EndpointEvents(std::move(on_event)),
        p_(std::move(p)),
        topic_(std::move(topic)),
        type_(std::move(type)),
        on_sample_(std::move(on_sample)),
        flow_(std::move(flow)) {}
  ~ReaderImpl() override {
    if (fdds::DataReader* r = reader_.load()) {
      r->set_listener(nullptr);
      p_->subscriber->delete_datareader(r);
    }
  }
  int matchedWriters() const override { return matched_.load(); }
  Guid guid() const override {
    const fdds::DataReader* r = reader_.load();
    return r ? toGuid(r->guid()) : Guid{};
  }
  const std::string& topic() const override { return topic_; }
  // The writers that left since the reader last had one whose participant was dropped: asked
  // when needed, so the order of Fast DDS's two callbacks (the unmatch, the participant's drop)
  // does not matter.
  int writersLost() const override {
    std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> left;
    {
      std::lock_guard<std::mutex> lock(left_mutex_);
      if (matched_.load() > 0) return 0;
      left = left_;
    }
    int n = 0;
    for (const auto& p : left)
      n += p_->wasDropped(p) ? 1 : 0;
    return n;
  }

  void on_data_available(fdds::DataReader* r) override {
    // A sample can come while create_datareader() is still running, before it returned the
    // reader (a transient-local writer of another process answers the reader's announcement at
    // once): the reader is the one Fast DDS names here. Taking from the unset member crashed a
    // node at start-up (SIGSEGV in take_next_sample, 1 of 10 four-process runs, 2026-12-22).
    fdds::DataReader* none = nullptr;
    reader_.compare_exchange_strong(none, r);
    {
      std::lock_guard<std::mutex> lock(pause_mutex_);
      if (paused_) {  // resume() takes it; tell it to look again
        pending_ = true;
        return;
      }
    }
    if (takeAll()) return;
    // Paused: resume() (elsewhere) takes the rest. Never here: this is a DDS thread.
    if (flow_.paused) flow_.paused();
  }

  void resume() override {
    if (!reader_.load()) return;
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(pause_mutex_);
        pending_ = false;
      }
      if (!takeAll()) {  // full again: stay paused, resume later
        if (flow_.paused) flow_.paused();
        return;
      }
      std::lock_guard<std::mutex> lock(pause_mutex_);
      if (!pending_) {
        paused_ = false;
        return;
      }
    }
  }

  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus& s) override {
    {
      // The writer whose leaving took the reader to none: whether its participant was dropped
      // says whether the input was cut or ended (one that leaves while another writer is
      // matched, a crashed node's old participant after its respawn, ends nothing).
      std::lock_guard<std::mutex> lock(left_mutex_);
      if (s.current_count_change > 0) left_.clear();
      if (s.current_count_change < 0 && s.current_count == 0) {
        eprosima::fastrtps::rtps::GUID_t g;
        eprosima::fastrtps::rtps::iHandle2GUID(g, s.last_publication_handle);
        left_.push_back(g.guidPrefix);
      }
    }
    matchedChanged(s.current_count, s.current_count_change);
  }
  void on_requested_deadline_missed(fdds::DataReader*,
                                    const fdds::RequestedDeadlineMissedStatus& s) override {
    emit(TopicEvent::Kind::kDeadlineMissed, s.total_count);
  }
  void on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& s) override {
    if (s.not_alive_count_change > 0) emit(TopicEvent::Kind::kLivelinessLost, s.not_alive_count);
    if (s.alive_count_change > 0) emit(TopicEvent::Kind::kLivelinessRegained, s.alive_count);
  }
  void on_sample_lost(fdds::DataReader*, const fdds::SampleLostStatus& s) override {
    if (s.total_count_change > 0) emit(TopicEvent::Kind::kSampleLost, s.total_count);
  }
  std::atomic<fdds::DataReader*> reader_{nullptr};

 private:
  // Takes and hands on every available sample; false when admit() paused the reader first.
  bool takeAll() {
    fdds::SampleInfo info;
    for (;;) {
      const bool drop = flow_.admit && !flow_.admit();
      if (drop && !flow_.dropped) {
        std::lock_guard<std::mutex> lock(pause_mutex_);
        paused_ = true;
        return false;
      }
      std::shared_ptr<void> data = makeSample(type_);
      (void)takeUndecodable();
      const auto rc = reader_.load()->take_next_sample(data.get(), &info);
      // A payload that did not decode: Fast DDS 2.9.1 removes it and answers NO_DATA, whatever
      // may follow it in the history, so look again.
      if (takeUndecodable()) {
        emit(TopicEvent::Kind::kUndecodable, ++undecodable_);
        continue;
      }
      if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return true;
      if (!info.valid_data) continue;
      if (drop)
        flow_.dropped();
      else if (on_sample_)
        on_sample_(std::move(data));
    }
  }

  std::shared_ptr<Participant::Impl> p_;
  std::string topic_, type_;
  std::function<void(SampleHandle)> on_sample_;
  ReaderFlow flow_;
  std::mutex pause_mutex_;
  bool paused_ = false;   // admit() said no: only resume() takes
  bool pending_ = false;  // data arrived while paused
  int32_t undecodable_ = 0;
  mutable std::mutex left_mutex_;
  // The participant of the writer whose leaving took the reader to none (since the last match).
  std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> left_;
};

}  // namespace

std::unique_ptr<TopicWriter> Participant::createWriter(
    const std::string& topic, const std::string& type_name, const QosSettings& qos,
    std::function<void(const TopicEvent&)> on_event) {
  fdds::Topic* t = impl_->topic(topic, type_name);
  auto w = std::make_unique<WriterImpl>(impl_, topic, qos.history_depth, std::move(on_event));
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  applyCommon(wq, qos);
  wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  if (impl_->maxSize(type_name) > kLargeType)
    wq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  // Heartbeats (the writer asking readers to acknowledge) every 5 ms instead of Fast DDS's 3 s:
  // they are sent only while samples are unacknowledged, and lossless flow control
  // (waitForAcknowledgments) would otherwise stall up to 3 s per wait across processes.
  wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5'000'000);
  w->writer_ = impl_->publisher->create_datawriter(t, wq, w.get(), fdds::StatusMask::all());
  if (!w->writer_) throw DdsError("cannot create a writer on topic '" + topic + "'");
  return w;
}

std::unique_ptr<TopicReader> Participant::createReader(
    const std::string& topic, const std::string& type_name, const QosSettings& qos,
    std::function<void(SampleHandle)> on_sample, std::function<void(const TopicEvent&)> on_event,
    ReaderFlow flow) {
  fdds::Topic* t = impl_->topic(topic, type_name);
  auto r = std::make_unique<ReaderImpl>(impl_, topic, type_name, std::move(on_sample),
                                        std::move(on_event), std::move(flow));
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  applyCommon(rq, qos);
  if (qos.reliable) {
    // Keep all unread samples up to the depth, and refuse more (unacknowledged: the writer keeps
    // them and resends): a paused reader (ReaderFlow) never has its oldest unread sample
    // replaced, as keep-last would.
    rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    rq.resource_limits().max_samples = qos.history_depth;
    rq.resource_limits().max_samples_per_instance = qos.history_depth;
    rq.resource_limits().allocated_samples = std::min(qos.history_depth, 100);
  }
  if (impl_->maxSize(type_name) > kLargeType)
    rq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  r->reader_ = impl_->subscriber->create_datareader(t, rq, r.get(), fdds::StatusMask::all());
  if (!r->reader_.load()) throw DdsError("cannot create a reader on topic '" + topic + "'");
  return r;
}

}  // namespace fusion::runtime
