// The participant's life and queries, and the QoS and waiting helpers every endpoint uses.
#include "participant_impl.hpp"

namespace fusion::runtime {

using namespace participant_detail;  // NOLINT: the participant's shared Fast DDS helpers

const char* toString(TopicEvent::Kind k) {
  switch (k) {
    case TopicEvent::Kind::kMatched:
      return "matched";
    case TopicEvent::Kind::kUnmatched:
      return "unmatched";
    case TopicEvent::Kind::kDeadlineMissed:
      return "deadline missed";
    case TopicEvent::Kind::kLivelinessLost:
      return "liveliness lost";
    case TopicEvent::Kind::kLivelinessRegained:
      return "liveliness regained";
    case TopicEvent::Kind::kUndecodable:
      return "undecodable sample";
    case TopicEvent::Kind::kSampleLost:
      return "samples lost";
  }
  return "?";
}

QosSettings defaultQos(QosRole role) {
  QosSettings q;
  switch (role) {
    case QosRole::kSensor:
      q.history_depth = 100;
      break;
    case QosRole::kEstimate:
      q.history_depth = 10;
      break;
    case QosRole::kCommand:
      q.transient_local = true;
      q.history_depth = 10;
      break;
    case QosRole::kHealth:
      q.transient_local = true;
      q.history_depth = 1;
      break;
  }
  return q;
}

bool waitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= end) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->discovery = nullptr;
    impl_->dropped = nullptr;
  }
  impl_->participant->set_listener(nullptr);
  impl_->participant->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

Guid Participant::guid() const {
  return toGuid(impl_->participant->guid());
}

int Participant::domain() const {
  return static_cast<int>(impl_->participant->get_domain_id());
}

int Participant::droppedParticipants() const {
  return impl_->dropped_count.load();
}

void Participant::onParticipantDropped(std::function<void(const std::string&)> callback) {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->dropped = std::move(callback);
  }
  impl_->participant->set_listener(impl_.get(), fdds::StatusMask::none());
}

void Participant::onDiscovery(std::function<void(const DiscoveredEndpoint&)> callback) {
  {
    std::lock_guard<std::mutex> lock(impl_->discovery_mutex);
    impl_->discovery = std::move(callback);
  }
  impl_->participant->set_listener(impl_.get(), fdds::StatusMask::none());
}

}  // namespace fusion::runtime
