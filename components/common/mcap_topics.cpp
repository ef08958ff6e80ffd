#include "mcap_topics.hpp"

#include <map>

#include "fusion/estimation/status.hpp"
#include "fusion/runtime/wire_schema.hpp"
#include "fusion/runtime/wire_types.hpp"

namespace fusion::components {

namespace {

std::string schemaOf(const std::string& type) {
  runtime::WireSchema s;
  return runtime::wireSchema(type, &s) ? s.name : type;
}

std::string accepted(const std::vector<std::string>& types) {
  std::string out;
  for (std::size_t i = 0; i < types.size(); ++i)
    out += (i == 0 ? "" : i + 1 == types.size() ? " or " : ", ") + schemaOf(types[i]);
  return out;
}

}  // namespace

McapTopics::McapTopics(const std::string& file, std::vector<Want> wants, const std::string& who,
                       std::function<void(const std::string&)> warn)
    : file_(file), wants_(std::move(wants)), warn_(std::move(warn)) {
  // A first pass finds each topic's channel (channels come before their messages): it stops
  // as soon as all are known, and reads the whole file only to say that one is missing.
  std::map<std::string, const mcap::Channel*> found;
  mcap::Reader scan(file);
  mcap::MessageView m;
  auto all_found = [&] {
    for (const auto& w : wants_) {
      bool have = false;
      for (const auto& [id, c] : scan.channels())
        if (c.topic == w.topic) have = true;
      if (!have) return false;
    }
    return true;
  };
  while (!all_found() && scan.next(&m)) {
  }
  types_.resize(wants_.size());
  for (std::size_t i = 0; i < wants_.size(); ++i) {
    const Want& w = wants_[i];
    const mcap::Channel* ch = nullptr;
    for (const auto& [id, c] : scan.channels())
      if (c.topic == w.topic) ch = &c;
    if (!ch) {
      std::string topics;
      for (const auto& [id, c] : scan.channels()) {
        const mcap::Schema* s = scan.schemaOf(c);
        topics += (topics.empty() ? "" : ", ") + c.topic + " (" + (s ? s->name : "no schema") + ")";
      }
      throw estimation::ConfigError(who + "." + w.param,
                                    file + " has no topic " + w.topic +
                                        " (its topics: " + (topics.empty() ? "none" : topics) + ")",
                                    w.topic);
    }
    const mcap::Schema* s = scan.schemaOf(*ch);
    const std::string type = s ? runtime::wireTypeOfSchema(s->name) : "";
    bool ok = false;
    for (const auto& t : w.types)
      ok = ok || t == type;
    if (!ok)
      throw estimation::ConfigError(who + "." + w.param,
                                    file + ": topic " + w.topic + " is " +
                                        (s ? s->name : "without a schema") +
                                        "; this driver reads " + accepted(w.types),
                                    w.topic);
    if (ch->message_encoding != "cdr")
      throw estimation::ConfigError(who + "." + w.param,
                                    file + ": topic " + w.topic + " is encoded as '" +
                                        ch->message_encoding + "', not cdr (ROS 2)",
                                    w.topic);
    types_[i] = type;
    samples_.push_back(runtime::newSample(type));
  }
  counts_.assign(wants_.size(), 0);
  reader_ = std::make_unique<mcap::Reader>(file);
}

McapTopics::~McapTopics() = default;

void McapTopics::forwardIssues() {
  const auto& issues = reader_->issues();
  for (; issues_seen_ < issues.size(); ++issues_seen_)
    warn_(file_ + ": byte " + std::to_string(issues[issues_seen_].offset) + ": " +
          issues[issues_seen_].what);
}

bool McapTopics::next(Message* out) {
  mcap::MessageView m;
  for (;;) {
    const bool more = reader_->next(&m);
    forwardIssues();
    if (!more) return false;
    if (m.channel_id >= channel_want_.size()) channel_want_.resize(m.channel_id + 1u, -2);
    int& w = channel_want_[m.channel_id];
    if (w == -2) {
      w = -1;
      const auto& c = reader_->channels().at(m.channel_id);
      for (std::size_t i = 0; i < wants_.size(); ++i)
        if (c.topic == wants_[i].topic) {
          const mcap::Schema* s = reader_->schemaOf(c);
          // A second channel on the topic with another type is not read (said once).
          if (s && runtime::wireTypeOfSchema(s->name) == types_[i])
            w = static_cast<int>(i);
          else
            warn_(file_ + ": a second channel of " + c.topic + " (id " + std::to_string(c.id) +
                  ") has another type (" + (s ? s->name : "no schema") + "): not read");
        }
    }
    if (w < 0) continue;
    const auto i = static_cast<std::size_t>(w);
    out->want = i;
    out->type = &types_[i];
    out->log_time = m.log_time;
    out->number = ++counts_[i];
    out->offset = m.offset;
    out->sample = runtime::deserializeSample(types_[i], m.data, m.size, samples_[i].get())
                      ? samples_[i].get()
                      : nullptr;
    return true;
  }
}

std::string McapTopics::where(const Message& m) const {
  return file_ + ": " + wants_[m.want].topic + " message " + std::to_string(m.number) + " (byte " +
         std::to_string(m.offset) + ")";
}

}  // namespace fusion::components
