// Component's own members: each forwards to its ComponentHost.
#include "component_host.hpp"

namespace fusion::runtime {

Component::~Component() = default;

void Component::onTopicEvent(const std::string& role, const TopicEvent& e) {
  switch (e.kind) {
    case TopicEvent::Kind::kMatched:
    case TopicEvent::Kind::kUnmatched:
      log().debug(role, ": ", toString(e.kind), " (now ", e.total, ")");
      break;
    case TopicEvent::Kind::kDeadlineMissed:
      ++counter(role + "_deadline_missed");
      log().warn(role, ": deadline missed (total ", e.total, ")");
      break;
    case TopicEvent::Kind::kLivelinessLost:
      ++counter(role + "_liveliness_lost");
      log().warn(role, ": writer liveliness lost (", e.total, " not alive)");
      break;
    case TopicEvent::Kind::kLivelinessRegained:
      log().info(role, ": writer alive again");
      break;
    case TopicEvent::Kind::kUndecodable:  // counted by the runtime, never forwarded
      break;
    case TopicEvent::Kind::kSampleLost:
      counter(role + "_samples_lost") = e.total;
      if (e.total <= 5 || e.total % 1000 == 0)
        log().warn(role, ": samples lost on the way (", e.total,
                   " so far): its writer replaced them before this reader took them in (a reader "
                   "too slow for a writer that does not wait, or a lossy link)");
      break;
  }
}

const std::string& Component::name() const {
  return host_->config().name;
}
const std::string& Component::vehicle() const {
  return host_->vehicle();
}
const Params& Component::params() const {
  return host_->config().params;
}
const LaunchConfig& Component::launchConfig() const {
  return host_->launch();
}
bool Component::rejoining() const {
  return host_->rejoining();
}
const Clock& Component::clock() const {
  return host_->clock();
}
const Logger& Component::log() const {
  return host_->log();
}
TimerService::Id Component::every(double period_s, std::function<void()> cb) {
  return host_->every(period_s, std::move(cb));
}
void Component::cancelTimer(TimerService::Id id) {
  host_->cancel(id);
}
void Component::setHealth(HealthStatus s, std::string m) {
  host_->setHealth(s, std::move(m));
}
int64_t& Component::counter(const std::string& n) {
  return host_->counter(n);
}
std::size_t Component::callbacksQueued() const {
  return host_->callbacksQueued();
}

double Component::cpuSeconds() const {
  return host_->cpuSeconds();
}
void Component::setProblem(const std::string& key, const std::string& text) {
  host_->setProblem(key, text);
}
void Component::clearProblem(const std::string& key) {
  host_->clearProblem(key);
}
std::shared_ptr<TopicWriter> Component::makeWriter(const std::string& role, const char* type) {
  return host_->writer(role, type);
}
void Component::makeReader(const std::string& role, const char* type,
                           std::function<void(const void*)> cb) {
  host_->reader(role, type, std::move(cb));
}
void Component::makeTopicReader(const std::string& topic, const char* type, const QosSettings& qos,
                                std::function<void(const void*)> cb) {
  const auto& declared = launchConfig().components.at(name()).by_name_subscriptions;
  if (std::find(declared.begin(), declared.end(), topic) == declared.end())
    throw std::logic_error("component '" + name() + "' subscribes to '" + topic +
                           "' by name, but its type's subscribes_by_name does not list it (the "
                           "topic graph, and a secured vehicle's permissions, would miss it)");
  host_->topicReader(topic, topic, type, qos, std::move(cb));
}

}  // namespace fusion::runtime
