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
  WriterImpl(std::shared_ptr<Participant::Impl> p, std::string topic, const QosSettings& qos,
             SampleCopier copy, std::function<void(const TopicEvent&)> on_event)
      : EndpointEvents(std::move(on_event)),
        p_(std::move(p)),
        topic_(std::move(topic)),
        depth_(qos.history_depth),
        direct_(directInProcess(qos)),
        transient_(qos.transient_local),
        copy_(copy) {}
  ~WriterImpl() override { close(); }
  void close() override {
    std::lock_guard<std::mutex> lock(close_mutex_);
    if (!writer_) return;
    writer_->set_listener(nullptr);
    {
      // The (writer, reader) pairs stay: a reader may still hold DDS copies of samples it was
      // handed directly (paused), which it must leave after the writer is gone too. The
      // reader removes its pairs when it goes.
      std::lock_guard<std::mutex> l(readers_mutex_);
      local_.clear();
    }
    p_->publisher->delete_datawriter(writer_);
    writer_ = nullptr;
  }
  // In-process readers get a copy directly (participant_detail::LocalReader); DDS gets the
  // sample only when a reader elsewhere is matched, or always for a transient-local writer (its
  // DDS history is what a late reader, of this process or another, is given; the direct
  // readers leave their DDS copies undecoded).
  bool write(const void* sample) override {
    if (!writer_) return false;
    if (!direct_) return writer_->write(const_cast<void*>(sample));
    bool dds;
    {
      std::lock_guard<std::mutex> lock(readers_mutex_);
      if (unresolved_ > 0) resolve();
      dds = transient_ || through_dds_ > 0;
      if (!local_.empty()) {
        const SampleHandle copy = copy_(sample);
        for (const auto& r : local_)
          (*r.second)(copy);
      }
      written_ = true;
    }
    return !dds || writer_->write(const_cast<void*>(sample));
  }
  void setWriter(fdds::DataWriter* w) {
    writer_ = w;
    std::lock_guard<std::mutex> lock(readers_mutex_);
    guid_ = toGuid(w->guid());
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

  void on_publication_matched(fdds::DataWriter* w,
                              const fdds::PublicationMatchedStatus& s) override {
    if (direct_) {
      eprosima::fastrtps::rtps::GUID_t g;
      eprosima::fastrtps::rtps::iHandle2GUID(g, s.last_subscription_handle);
      const Guid id = toGuid(g);
      std::lock_guard<std::mutex> lock(readers_mutex_);
      if (guid_ == Guid{}) guid_ = toGuid(w->guid());  // matched inside create_datawriter()
      if (s.current_count_change > 0) {
        const bool here = g.guidPrefix == p_->prefix;
        matched_readers_[id] = here ? kUnresolved : kThroughDds;
        ++(here ? unresolved_ : through_dds_);
        if (here) resolve();
      } else if (s.current_count_change < 0) {
        const auto it = matched_readers_.find(id);
        if (it != matched_readers_.end()) {
          if (it->second == kUnresolved) --unresolved_;
          if (it->second == kThroughDds) --through_dds_;
          if (it->second == kDirect)  // its pair stays (see close())
            local_.erase(std::remove_if(local_.begin(), local_.end(),
                                        [&](const auto& r) { return r.first == id; }),
                         local_.end());
          matched_readers_.erase(it);
        }
      }
    }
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
  // A reader of this process matched before it was registered (inside create_datareader) is
  // looked up again at the next write. A direct one matched before the first write gets the
  // samples from then on; one that must take through DDS, or a late one of a transient-local
  // writer (its history is in DDS), counts as a reader elsewhere. Under readers_mutex_.
  void resolve() {
    for (auto& [id, state] : matched_readers_) {
      if (state != kUnresolved) continue;
      const auto r = p_->localReader(id);
      if (!r) continue;  // not registered yet
      --unresolved_;
      if (r->direct && !(transient_ && written_)) {
        state = kDirect;
        local_.emplace_back(id, r);
        std::lock_guard<std::mutex> l(p_->local_mutex);
        p_->direct_pairs.insert({guid_, id});
      } else {
        state = kThroughDds;
        ++through_dds_;
      }
    }
  }
  mutable std::mutex close_mutex_;
  std::shared_ptr<Participant::Impl> p_;
  std::string topic_;
  int depth_;
  Guid guid_{};
  const bool direct_;     // delivers to this process's readers without DDS
  const bool transient_;  // always writes to DDS: its history is for late readers
  SampleCopier copy_;
  enum ReaderState { kUnresolved, kDirect, kThroughDds };
  std::mutex readers_mutex_;  // the matched readers: a DDS thread changes them, write() reads
  std::map<Guid, ReaderState> matched_readers_;
  std::vector<std::pair<Guid, std::shared_ptr<LocalReader>>> local_;  // the direct readers
  int unresolved_ = 0, through_dds_ = 0;
  bool written_ = false;  // a sample was written (transient local: a later reader takes history)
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
    if (local_) {
      {
        std::lock_guard<std::mutex> lock(local_->mutex);  // waits for a delivery under way
        local_->open = false;
      }
      std::lock_guard<std::mutex> lock(p_->local_mutex);
      p_->local_readers.erase(local_guid_);
      for (auto it = p_->direct_pairs.begin(); it != p_->direct_pairs.end();)
        it = it->second == local_guid_ ? p_->direct_pairs.erase(it) : std::next(it);
    }
    if (fdds::DataReader* r = reader_.load()) {
      r->set_listener(nullptr);
      p_->subscriber->delete_datareader(r);
    }
  }
  // After create_datareader: this process's writers find it (participant_detail::LocalReader).
  // A direct reader is handed their samples and leaves the copies DDS delivers too.
  void registerLocal(bool direct, int depth) {
    direct_ = direct;
    local_ = std::make_shared<LocalReader>();
    local_->direct = direct;
    // As for a sample taken from DDS within a publisher's write(): admit() notes a full queue,
    // and the publisher waits for room after its write (strand.hpp); a writer outside such a
    // scope does not wait, and the sample is queued all the same (nothing in-process is lost).
    // While the reader is paused (samples from elsewhere filled the queue: a flood from another
    // participant), the samples of this process are queued without holding their writer back,
    // up to the history depth that held them when they came through DDS: a flood on a topic
    // must not stall the vehicle's own sensors (a held driver's samples come late).
    local_->deliver = [this, depth](SampleHandle s) {
      bool hold = true;
      {
        std::lock_guard<std::mutex> lock(pause_mutex_);
        if (paused_)
          hold = ++queued_while_paused_ > depth;
        else
          queued_while_paused_ = 0;
      }
      if (hold && flow_.admit) (void)flow_.admit();
      if (on_sample_) on_sample_(std::move(s));
    };
    local_guid_ = guid();
    std::lock_guard<std::mutex> lock(p_->local_mutex);
    p_->local_readers[local_guid_] = local_;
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
    // One taker at a time: samples of this process's writers arrive inside their write() while
    // a receive thread may be taking those of another process's.
    std::lock_guard<std::mutex> take_lock(take_mutex_);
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
      // A sample a writer of this process handed this reader directly (WriterImpl::write): the
      // DDS copy is for readers elsewhere, and is left.
      if (direct_ && info.sample_identity.writer_guid().guidPrefix == p_->prefix &&
          p_->deliversDirectly(toGuid(info.sample_identity.writer_guid()), local_guid_))
        continue;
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
  std::mutex take_mutex_;
  std::shared_ptr<LocalReader> local_;  // how this process's writers reach it
  Guid local_guid_{};
  std::atomic<bool> direct_{false};  // read on DDS threads
  std::mutex pause_mutex_;
  bool paused_ = false;          // admit() said no: only resume() takes
  bool pending_ = false;         // data arrived while paused
  int queued_while_paused_ = 0;  // samples of this process queued since the pause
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
  auto w =
      std::make_unique<WriterImpl>(impl_, topic, qos, sampleCopier(type_name), std::move(on_event));
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  applyCommon(wq, qos);
  wq.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  if (impl_->maxSize(type_name) > kLargeType)
    wq.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  // Heartbeats (the writer asking readers to acknowledge) every 5 ms instead of Fast DDS's 3 s:
  // they are sent only while samples are unacknowledged, and lossless flow control
  // (waitForAcknowledgments) would otherwise stall up to 3 s per wait across processes.
  wq.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 5'000'000);
  fdds::DataWriter* dw =
      impl_->publisher->create_datawriter(t, wq, w.get(), fdds::StatusMask::all());
  if (!dw) throw DdsError("cannot create a writer on topic '" + topic + "'");
  w->setWriter(dw);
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
  r->registerLocal(directInProcess(qos), qos.history_depth);
  return r;
}

}  // namespace fusion::runtime
