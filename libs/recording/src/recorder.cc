#include <vacgrasp/recording/recorder.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <sstream>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/cdr/idl.hpp>

namespace vacgrasp::mcap {

void RecorderOptions::validate() const {
  if (output.empty()) throw McapError("output: expected a file name, got ''");
  if (!all && topics.empty()) throw McapError("topics: give topic names or all: true");
  if (!exclude.empty()) {
    try {
      std::regex re(exclude);
    } catch (const std::regex_error& e) {
      throw McapError("exclude: invalid regex '" + exclude + "': " + e.what());
    }
  }
  if (snapshot_s < 0) throw McapError("snapshot_s: expected >= 0, got " + std::to_string(snapshot_s));
  if (snapshot_s > 0 && (split.max_file_bytes || split.max_duration_ns))
    throw McapError("snapshot_s: snapshot mode writes one file per trigger; do not combine it with split");
  if (split.max_duration_ns < 0) throw McapError("split duration: expected >= 0");
}

bool RecorderOptions::selects(const std::string& topic) const {
  const bool named = all || std::find(topics.begin(), topics.end(), topic) != topics.end();
  if (!named) return false;
  if (!exclude.empty() && std::regex_search(topic, std::regex(exclude))) return false;
  return true;
}

struct RecorderCore::Topic {
  TopicCounts counts;
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  // header.seq tracking, when the type starts with a vg::Header
  std::shared_ptr<idl::Definitions> defs;
  const idl::StructDef* root = nullptr;
  bool has_header_seq = false;
  // The snapshot triggers of this topic's type, with the watched values of the
  // previous sample: a trigger fires when its condition begins, not at every
  // sample while it holds.
  struct Watch {
    const SnapshotTrigger* trigger = nullptr;
    const idl::EnumDef* enum_def = nullptr;  // the type of trigger->enum_field
    bool seen = false;
    bool last_enum_match = false;
    std::int64_t last_nonzero_value = 0;
  };
  std::vector<Watch> watches;
  bool seen_seq = false;
  std::uint64_t last_seq = 0;
};

RecorderCore::RecorderCore(RecorderOptions options, std::function<std::string(const std::string&)> schema_for)
    : options_(std::move(options)), schema_for_(std::move(schema_for)) {
  options_.validate();
  if (!options_.exclude.empty()) exclude_.emplace(options_.exclude);
  if (options_.snapshot_s <= 0) writer_ = std::make_unique<RotatingWriter>(options_.output, options_.writer, options_.split);
}

RecorderCore::~RecorderCore() {
  try {
    close();
  } catch (...) {
    // close() explicitly to see errors
  }
}

KeyValueMap RecorderCore::qos_metadata(const std::string& qos) {
  KeyValueMap m;
  if (qos.empty()) return m;
  m["qos"] = qos;
  std::istringstream in(qos);
  std::string item;
  while (in >> item) {
    const auto eq = item.find('=');
    if (eq != std::string::npos) m["qos." + item.substr(0, eq)] = item.substr(eq + 1);
  }
  return m;
}

void RecorderCore::add_attachment(const std::string& name, const std::string& media_type, const std::string& data) {
  const auto now = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  Attachment a{now, now, name, media_type, data};
  attachments_.push_back(a);
  if (writer_) writer_->write_attachment(a);
}

RecorderCore::Topic& RecorderCore::topic_for(const std::string& topic, const std::string& type_name,
                                             const std::string& qos) {
  auto it = topics_.find(topic);
  if (it != topics_.end()) return *it->second;
  auto t = std::make_unique<Topic>();
  t->counts.topic = topic;
  t->counts.type_name = type_name;
  const std::string schema_text = schema_for_(type_name);
  std::uint16_t schema_id;
  auto s = schema_ids_.find(type_name);
  if (s != schema_ids_.end()) {
    schema_id = s->second;
  } else if (writer_) {
    try {
      schema_id = writer_->add_schema(type_name, "omgidl", schema_text);
    } catch (const McapError& e) {
      throw McapError(fail(e));
    }
    schema_ids_[type_name] = schema_id;
  } else {
    schema_id = static_cast<std::uint16_t>(next_schema_id_++);
    schema_ids_[type_name] = schema_id;
  }
  if (writer_) {
    try {
      t->channel_id = writer_->add_channel(schema_id, topic, "cdr", qos_metadata(qos));
    } catch (const McapError& e) {
      throw McapError(fail(e));
    }
  } else {
    t->channel_id = static_cast<std::uint16_t>(next_channel_id_++);
  }
  // Loss detection needs the schema: every vacgrasp type starts with a Header.
  try {
    t->defs = std::make_shared<idl::Definitions>(idl::Definitions::parse(schema_text, type_name));
    t->root = t->defs->find_struct(type_name);
    if (t->root && !t->root->members.empty() && t->root->members[0].name == "header" &&
        t->root->members[0].type->kind == idl::Kind::Struct) {
      for (const auto& m : t->root->members[0].type->struct_def->members)
        if (m.name == "seq" && m.type->kind == idl::Kind::UInt64) t->has_header_seq = true;
    }
    for (const SnapshotTrigger& trigger : options_.snapshot_triggers) {
      if (trigger.type_name != type_name || !t->root) continue;
      Topic::Watch w;
      w.trigger = &trigger;
      if (!trigger.enum_field.empty()) {
        for (const auto& m : t->root->members) {
          if (m.name == trigger.enum_field && m.type->kind == idl::Kind::Enum) w.enum_def = m.type->enum_def;
        }
      }
      t->watches.push_back(w);
    }
  } catch (const idl::IdlError&) {
    t->root = nullptr;  // recorded all the same, just without loss counting
  }
  Topic& ref = *t;
  topics_[topic] = std::move(t);
  topic_qos_[topic] = qos;  // for the channels of snapshot files
  return ref;
}

void RecorderCore::add_topic(const std::string& topic, const std::string& type_name, const std::string& qos) {
  if (failed_ || !selected(topic)) return;
  topic_for(topic, type_name, qos);
}

bool RecorderCore::selected(const std::string& topic) {
  // Cached: the exclude regex is not evaluated per sample.
  auto it = selection_.find(topic);
  if (it != selection_.end()) return it->second;
  const bool named = options_.all || std::find(options_.topics.begin(), options_.topics.end(), topic) != options_.topics.end();
  const bool yes = named && !(exclude_ && std::regex_search(topic, *exclude_));
  selection_[topic] = yes;
  return yes;
}

bool RecorderCore::on_sample(const std::string& topic, const std::string& type_name, const std::uint8_t* cdr,
                             std::size_t size, std::int64_t receive_time_ns, std::int64_t source_time_ns) {
  if (failed_) {
    if (selected(topic)) ++refused_after_failure_;
    return false;
  }
  if (closed_ || !selected(topic)) return false;
  Topic& t = topic_for(topic, type_name, "");
  ++t.counts.received;
  const std::uint64_t log_time = static_cast<std::uint64_t>(std::max<std::int64_t>(receive_time_ns, 0));
  const std::uint64_t publish_time = static_cast<std::uint64_t>(std::max<std::int64_t>(source_time_ns, 0));
  if (t.root && (t.has_header_seq || !t.watches.empty())) {
    try {
      if (t.has_header_seq) {
        if (auto seq = cdr::read_number(*t.root, cdr, size, "header.seq")) {
          const auto s = static_cast<std::uint64_t>(*seq);
          if (t.seen_seq && s > t.last_seq + 1) t.counts.lost += s - t.last_seq - 1;
          // s <= last: a restarted writer; start counting again from it.
          t.last_seq = s;
          t.seen_seq = true;
        }
      }
      for (Topic::Watch& w : t.watches) {
        if (options_.snapshot_s <= 0) break;
        const SnapshotTrigger& tr = *w.trigger;
        bool enum_match = false;
        if (w.enum_def) {
          const auto value = cdr::read_number(*t.root, cdr, size, tr.enum_field);
          enum_match = value && w.enum_def->name_of(static_cast<std::int64_t>(*value)) == tr.enum_value;
        }
        std::int64_t nonzero_value = 0;
        if (!tr.nonzero_field.empty()) {
          const auto value = cdr::read_number(*t.root, cdr, size, tr.nonzero_field);
          nonzero_value = value ? static_cast<std::int64_t>(*value) : 0;
        }
        const bool same_as_last = w.seen && w.last_enum_match == enum_match && w.last_nonzero_value == nonzero_value;
        if ((enum_match || nonzero_value != 0) && !same_as_last && trigger_pending_.empty())
          trigger_pending_ = tr.reason.empty() ? tr.type_name + " trigger" : tr.reason;
        w.seen = true;
        w.last_enum_match = enum_match;
        w.last_nonzero_value = nonzero_value;
      }
    } catch (const cdr::CdrError&) {
      // Malformed for its schema: recorded as is (the recorder never alters bytes).
    }
  }
  if (writer_) {
    ++accepted_;
    try {
      writer_->write_message(t.channel_id, t.sequence++, log_time, publish_time, cdr, size);
    } catch (const McapError& e) {
      throw McapError(fail(e));
    }
    ++t.counts.written;
    return true;
  }
  // Snapshot mode: ring buffer of the last snapshot_s seconds.
  ring_.push_back(Buffered{t.channel_id, t.sequence++, log_time, publish_time, std::vector<std::uint8_t>(cdr, cdr + size)});
  ring_bytes_ += size;
  const auto window = static_cast<std::uint64_t>(options_.snapshot_s * 1e9);
  while (!ring_.empty() && (ring_bytes_ > options_.snapshot_max_bytes || log_time - ring_.front().log_time_ns > window)) {
    ring_bytes_ -= ring_.front().data.size();
    ring_.pop_front();
  }
  return true;
}

void RecorderCore::poll() {
  if (!writer_ || closed_) return;
  try {
    writer_->poll();
  } catch (const McapError& e) {
    throw McapError(fail(e));
  }
}

std::string RecorderCore::fail(const McapError& e) {
  failed_ = true;
  closed_ = true;
  kept_ = writer_->durable_message_count();
  const std::string file = writer_->current_file();
  const bool footer = writer_->abandon();
  failure_ = std::string(e.what()) + "; recording stopped: " + file + " ends at its last complete chunk (" +
             std::to_string(kept_) + " messages kept, " + std::to_string(accepted_ - kept_) + " lost" +
             (footer ? "" : "; no room for its footer: read it with `vacgrasp bag recover`") + ")";
  return failure_;
}

std::uint64_t RecorderCore::lost_by_failure() const {
  return failed_ ? accepted_ - kept_ + refused_after_failure_ : 0;
}

std::string RecorderCore::take_snapshot_trigger() {
  std::string f;
  f.swap(trigger_pending_);
  return f;
}

void RecorderCore::write_snapshot_file(const std::string& path) {
  Writer w(path, options_.writer);
  for (const auto& [type, id] : schema_ids_) {
    Schema s;
    s.id = id;
    s.name = type;
    s.encoding = "omgidl";
    s.data = schema_for_(type);
    w.add_schema(s);
  }
  for (const auto& [name, t] : topics_) {
    Channel c;
    c.id = t->channel_id;
    c.schema_id = schema_ids_.at(t->counts.type_name);
    c.topic = name;
    c.message_encoding = "cdr";
    c.metadata = qos_metadata(topic_qos_[name]);
    w.add_channel(c);
  }
  for (const auto& a : attachments_) w.write_attachment(a);
  std::map<std::uint16_t, Topic*> by_channel;
  for (auto& [name, t] : topics_) by_channel[t->channel_id] = t.get();
  for (const auto& b : ring_) {
    w.write_message(b.channel_id, b.sequence, b.log_time_ns, b.publish_time_ns, b.data.data(), b.data.size());
    ++by_channel[b.channel_id]->counts.written;
  }
  w.close();
}

std::string RecorderCore::trigger_snapshot(const std::string& reason) {
  if (writer_) {
    if (closed_) return "";
    try {
      writer_->flush();
    } catch (const McapError& e) {
      throw McapError(fail(e));
    }
    return "";
  }
  if (ring_.empty()) return "";
  std::string stem = options_.output, ext = ".mcap";
  const auto dot = stem.rfind('.');
  if (dot != std::string::npos && stem.find('/', dot) == std::string::npos) {
    ext = stem.substr(dot);
    stem = stem.substr(0, dot);
  }
  const auto now = std::chrono::system_clock::now();
  const std::time_t sec = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&sec, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%S", &tm);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  char ms_text[8];
  std::snprintf(ms_text, sizeof ms_text, "%03d", static_cast<int>(ms));
  std::string path = stem + "_snapshot_" + stamp + ms_text + "Z" + ext;
  for (int k = 1; std::find(snapshot_files_.begin(), snapshot_files_.end(), path) != snapshot_files_.end(); ++k)
    path = stem + "_snapshot_" + stamp + ms_text + "Z_" + std::to_string(k) + ext;
  Attachment why{0, 0, "snapshot_reason.txt", "text/plain", reason};
  attachments_.push_back(why);
  write_snapshot_file(path);
  attachments_.pop_back();
  ring_.clear();
  ring_bytes_ = 0;
  snapshot_files_.push_back(path);
  return path;
}

void RecorderCore::close() {
  if (closed_) return;
  closed_ = true;
  if (!writer_) return;
  try {
    writer_->close();
  } catch (const McapError& e) {
    throw McapError(fail(e));
  }
}

std::vector<TopicCounts> RecorderCore::counts() const {
  std::vector<TopicCounts> out;
  for (const auto& [name, t] : topics_) out.push_back(t->counts);
  return out;
}

std::string RecorderCore::counts_text() const {
  std::ostringstream s;
  for (const auto& [name, t] : topics_)
    s << name << " (" << t->counts.type_name << "): received " << t->counts.received << ", written "
      << t->counts.written << ", lost " << t->counts.lost << "\n";
  return s.str();
}

std::vector<std::string> RecorderCore::files() const {
  if (writer_) return writer_->files();
  return snapshot_files_;
}

}  // namespace vacgrasp::mcap
