// The official MCAP conformance suite (416 files with the records a reader
// must yield, ../shared/data/mcap-conformance relative to the project root,
// README there): every file read in full, streamed (scan_file: every data
// record in file order, every field) and indexed (Reader: schemas, channels,
// messages in log-time order, statistics, attachments, metadata). Skips,
// saying so, only when the folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <vacgrasp/mcap/reader.hpp>

namespace mcap = vacgrasp::mcap;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kSuite = fs::path(VACGRASP_SHARED_DIR) / "data" / "mcap-conformance";

std::vector<fs::path> suite_files() {
  std::vector<fs::path> out;
  if (!fs::is_directory(kSuite)) return out;
  for (const auto& e : fs::recursive_directory_iterator(kSuite))
    if (e.path().extension() == ".mcap") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// A record as the suite's JSON writes it: type and its fields, every value a
// string (numbers), a list of byte strings (data) or a string map (metadata).
std::string bytes_text(const std::string& data) {
  json a = json::array();
  for (unsigned char c : data) a.push_back(std::to_string(c));
  return a.dump();
}
std::string map_text(const mcap::KeyValueMap& m) {
  json o = json::object();
  for (const auto& [k, v] : m) o[k] = v;
  return o.dump();
}
std::string record_text(const std::string& type, std::map<std::string, std::string> fields) {
  std::string s = type + " {";
  for (const auto& [k, v] : fields) s += " " + k + "=" + v;
  return s + " }";
}
std::string expected_text(const json& r) {
  std::map<std::string, std::string> fields;
  for (const auto& f : r["fields"]) fields[f[0].get<std::string>()] = f[1].is_string() ? f[1].get<std::string>() : f[1].dump();
  return record_text(r["type"].get<std::string>(), fields);
}
std::string text(const mcap::Header& h) { return record_text("Header", {{"library", h.library}, {"profile", h.profile}}); }
std::string text(const mcap::Schema& s) {
  return record_text("Schema", {{"data", bytes_text(s.data)}, {"encoding", s.encoding}, {"id", std::to_string(s.id)}, {"name", s.name}});
}
std::string text(const mcap::Channel& c) {
  return record_text("Channel", {{"id", std::to_string(c.id)},
                                 {"message_encoding", c.message_encoding},
                                 {"metadata", map_text(c.metadata)},
                                 {"schema_id", std::to_string(c.schema_id)},
                                 {"topic", c.topic}});
}
std::string text(const mcap::Message& m) {
  return record_text("Message", {{"channel_id", std::to_string(m.channel_id)},
                                 {"data", bytes_text(std::string(m.data.begin(), m.data.end()))},
                                 {"log_time", std::to_string(m.log_time_ns)},
                                 {"publish_time", std::to_string(m.publish_time_ns)},
                                 {"sequence", std::to_string(m.sequence)}});
}
std::string text(const mcap::Attachment& a) {
  return record_text("Attachment", {{"create_time", std::to_string(a.create_time_ns)},
                                    {"data", bytes_text(a.data)},
                                    {"log_time", std::to_string(a.log_time_ns)},
                                    {"media_type", a.media_type},
                                    {"name", a.name}});
}
std::string text(const mcap::Metadata& m) {
  return record_text("Metadata", {{"metadata", map_text(m.metadata)}, {"name", m.name}});
}
std::string text(const mcap::Statistics& s) {
  json counts = json::object();
  for (const auto& [k, v] : s.channel_message_counts) counts[std::to_string(k)] = std::to_string(v);
  return record_text("Statistics", {{"attachment_count", std::to_string(s.attachment_count)},
                                    {"channel_count", std::to_string(s.channel_count)},
                                    {"channel_message_counts", counts.dump()},
                                    {"chunk_count", std::to_string(s.chunk_count)},
                                    {"message_count", std::to_string(s.message_count)},
                                    {"message_end_time", std::to_string(s.message_end_time)},
                                    {"message_start_time", std::to_string(s.message_start_time)},
                                    {"metadata_count", std::to_string(s.metadata_count)},
                                    {"schema_count", std::to_string(s.schema_count)}});
}

struct Expected {
  std::vector<std::string> data_records;  // Header .. the record before DataEnd, file order
  std::vector<std::string> schemas, channels, attachments, metadata;
  std::vector<std::pair<std::uint64_t, std::string>> messages;  // log time, text; log-time order
  std::vector<std::string> messages_in_file_order;
  std::string statistics;                                        // "" when none
};

Expected expected_of(const fs::path& mcap_file) {
  fs::path json_file = mcap_file;
  json_file.replace_extension(".json");
  std::ifstream in(json_file);
  const json doc = json::parse(in);
  Expected e;
  bool data_end = false;
  for (const auto& r : doc["records"]) {
    const std::string type = r["type"].get<std::string>();
    if (type == "DataEnd") data_end = true;
    if (type == "Statistics") e.statistics = expected_text(r);
    if (data_end) continue;
    e.data_records.push_back(expected_text(r));
    if (type == "Schema") e.schemas.push_back(expected_text(r));
    if (type == "Channel") e.channels.push_back(expected_text(r));
    if (type == "Attachment") e.attachments.push_back(expected_text(r));
    if (type == "Metadata") e.metadata.push_back(expected_text(r));
    if (type == "Message") {
      std::uint64_t t = 0;
      for (const auto& f : r["fields"])
        if (f[0] == "log_time") t = std::stoull(f[1].get<std::string>());
      e.messages.emplace_back(t, expected_text(r));
      e.messages_in_file_order.push_back(expected_text(r));
    }
  }
  // Log-time order; equal times keep file order.
  std::stable_sort(e.messages.begin(), e.messages.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  return e;
}

std::string first_difference(const std::vector<std::string>& want, const std::vector<std::string>& got) {
  for (std::size_t i = 0; i < std::max(want.size(), got.size()); ++i) {
    const std::string w = i < want.size() ? want[i] : "(none)";
    const std::string g = i < got.size() ? got[i] : "(none)";
    if (w != g) return "record " + std::to_string(i) + ": expected " + w + "\n   got " + g;
  }
  return "";
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

// Both modes of one file; "" when it conforms, else what differs.
std::string check_streamed(const fs::path& file, const Expected& e) {
  std::vector<std::string> got;
  mcap::ScanCallbacks cb;
  cb.on_header = [&](const mcap::Header& h) { got.push_back(text(h)); };
  cb.on_schema = [&](const mcap::Schema& s) { got.push_back(text(s)); };
  cb.on_channel = [&](const mcap::Channel& c) { got.push_back(text(c)); };
  cb.on_message = [&](const mcap::Message& m) { got.push_back(text(m)); };
  cb.on_attachment = [&](const mcap::Attachment& a) { got.push_back(text(a)); };
  cb.on_metadata = [&](const mcap::Metadata& m) { got.push_back(text(m)); };
  try {
    const mcap::ScanResult r = mcap::scan_file(file.string(), cb, /*tolerant=*/false);
    if (!r.clean) return "scan not clean";
  } catch (const std::exception& ex) {
    return std::string("streamed: ") + ex.what();
  }
  const std::string d = first_difference(e.data_records, got);
  return d.empty() ? "" : "streamed: " + d;
}

std::string check_indexed(const fs::path& file, const Expected& e) {
  try {
    const mcap::Reader reader(file.string());
    std::vector<std::string> schemas, channels, messages, attachments, metadata;
    for (const auto& [id, s] : reader.schemas()) schemas.push_back(text(s));
    for (const auto& [id, c] : reader.channels()) channels.push_back(text(c));
    if (sorted(schemas) != sorted(e.schemas)) return "indexed schemas: " + first_difference(sorted(e.schemas), sorted(schemas));
    if (sorted(channels) != sorted(e.channels))
      return "indexed channels: " + first_difference(sorted(e.channels), sorted(channels));
    auto it = reader.messages();
    mcap::Message m;
    while (it.next(m)) messages.push_back(text(m));
    // Log-time order wherever the file has chunk indexes (the suite's "chx"
    // feature); a file without them is read whole, in file order (README).
    const bool has_chunk_index = file.filename().string().find("-chx") != std::string::npos;
    if (has_chunk_index && !reader.log_time_ordered()) return "indexed: chunk indexes present but not used";
    std::vector<std::string> want;
    for (const auto& [t, s] : e.messages) want.push_back(s);
    if (!reader.log_time_ordered()) want = e.messages_in_file_order;
    const std::string d = first_difference(want, messages);
    if (!d.empty()) return std::string("indexed messages (") + (reader.log_time_ordered() ? "log-time" : "file") + " order): " + d;
    if (reader.statistics() && text(*reader.statistics()) != e.statistics)
      return "indexed statistics: expected " + e.statistics + "\n   got " + text(*reader.statistics());
    if (!reader.attachment_indexes().empty()) {
      for (const auto& ai : reader.attachment_indexes()) attachments.push_back(text(reader.read_attachment(ai)));
      if (attachments != e.attachments) return "indexed attachments: " + first_difference(e.attachments, attachments);
    }
    if (!reader.metadata_indexes().empty()) {
      for (const auto& mi : reader.metadata_indexes()) metadata.push_back(text(reader.read_metadata(mi)));
      if (metadata != e.metadata) return "indexed metadata: " + first_difference(e.metadata, metadata);
    }
  } catch (const std::exception& ex) {
    return std::string("indexed: ") + ex.what();
  }
  return "";
}

TEST(McapConformance, EveryFileOfTheOfficialSuiteReadsInFullStreamedAndIndexed) {
  const auto files = suite_files();
  if (files.empty()) GTEST_SKIP() << "MCAP conformance suite not found at " << kSuite << " (../shared is not part of the project)";
  EXPECT_EQ(files.size(), 416u) << "the suite has 416 files (README)";
  int streamed_failures = 0, indexed_failures = 0;
  std::ostringstream report;
  for (const auto& f : files) {
    const Expected e = expected_of(f);
    const std::string s = check_streamed(f, e);
    const std::string i = check_indexed(f, e);
    if (!s.empty()) ++streamed_failures;
    if (!i.empty()) ++indexed_failures;
    if ((!s.empty() || !i.empty()) && streamed_failures + indexed_failures <= 40)
      report << f.filename().string() << ":\n  " << s << (s.empty() ? "" : "\n  ") << i << "\n";
  }
  EXPECT_EQ(streamed_failures, 0) << report.str();
  EXPECT_EQ(indexed_failures, 0) << report.str();
  std::cout << files.size() << " conformance files: " << streamed_failures << " streamed and " << indexed_failures
            << " indexed failures\n";
}

}  // namespace
