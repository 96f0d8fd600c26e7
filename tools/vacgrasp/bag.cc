#include <vacgrasp/mcap/bag_command.hpp>

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <vacgrasp/mcap/cdr.hpp>
#include <vacgrasp/mcap/idl.hpp>
#include <vacgrasp/mcap/reader.hpp>

namespace vacgrasp::mcap {

namespace {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::string human_bytes(std::uint64_t n) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(1);
  if (n >= (1ull << 30)) s << n / double(1ull << 30) << " GiB";
  else if (n >= (1ull << 20)) s << n / double(1ull << 20) << " MiB";
  else if (n >= 1024) s << n / 1024.0 << " KiB";
  else s << n << " B";
  return s.str();
}

std::string iso_time(std::uint64_t ns) {
  const std::time_t sec = static_cast<std::time_t>(ns / 1000000000ull);
  std::tm tm{};
  gmtime_r(&sec, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char frac[16];
  std::snprintf(frac, sizeof frac, ".%09lluZ", static_cast<unsigned long long>(ns % 1000000000ull));
  return std::string(buf) + frac;
}

double parse_number(const std::string& option, const std::string& text, double min) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v) && v >= min) return v;
  } catch (const std::logic_error&) {
  }
  std::ostringstream s;
  s << option << ": expected a number >= " << min << ", got '" << text << "'";
  throw UsageError(s.str());
}

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Options and positionals of one sub-command.
struct Parsed {
  std::vector<std::string> positional;
  std::multimap<std::string, std::string> options;
  std::string get(const std::string& k, const std::string& fallback = "") const {
    auto it = options.find(k);
    return it == options.end() ? fallback : it->second;
  }
};

Parsed parse_args(const std::vector<std::string>& args, std::size_t first, const std::set<std::string>& with_value,
                  const std::set<std::string>& flags = {}) {
  Parsed p;
  for (std::size_t i = first; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.size() > 1 && a[0] == '-') {
      std::string key = a, value;
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        key = a.substr(0, eq);
        value = a.substr(eq + 1);
      }
      if (flags.count(key)) {
        p.options.emplace(key, "1");
        continue;
      }
      if (!with_value.count(key)) throw UsageError("unknown option '" + key + "'");
      if (eq == std::string::npos) {
        if (i + 1 >= args.size()) throw UsageError(key + ": needs a value");
        value = args[++i];
      }
      p.options.emplace(key, value);
    } else {
      p.positional.push_back(a);
    }
  }
  return p;
}

// A decoder for one channel, when its schema is omgidl + cdr.
struct ChannelDecoder {
  std::shared_ptr<idl::Definitions> defs;
  const idl::StructDef* root = nullptr;
  std::string problem;  // why there is none
};

ChannelDecoder make_decoder(const Reader& reader, const Channel& channel) {
  ChannelDecoder d;
  const Schema* schema = reader.schema_of(channel);
  if (!schema) {
    d.problem = "channel has no schema";
    return d;
  }
  if (schema->encoding != "omgidl" || channel.message_encoding != "cdr") {
    d.problem = "schema encoding '" + schema->encoding + "' / message encoding '" + channel.message_encoding +
                "' is not omgidl/cdr";
    return d;
  }
  try {
    d.defs = std::make_shared<idl::Definitions>(idl::Definitions::parse(schema->data, "schema " + schema->name));
    d.root = d.defs->find_struct(schema->name);
    if (!d.root) d.problem = "schema text does not define struct '" + schema->name + "'";
  } catch (const idl::IdlError& e) {
    d.problem = e.what();
  }
  return d;
}

// ---- info

int cmd_info(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {});
  if (p.positional.size() != 1) throw UsageError("bag info: expected one FILE");
  const std::string& path = p.positional[0];

  struct ChannelInfo {
    Channel channel;
    std::string type;
    std::uint64_t count = 0;
    std::uint64_t first = 0, last = 0;
  };
  std::map<std::uint16_t, ChannelInfo> channels;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::string, std::uint64_t> compression_chunks;
  std::uint64_t compressed = 0, uncompressed = 0, messages = 0, chunks = 0;
  std::uint64_t start = 0, end = 0;
  std::vector<std::pair<std::string, std::uint64_t>> attachments;
  std::uint64_t metadata_count = 0;
  Header header;
  bool complete = false;
  std::vector<std::string> problems;

  std::unique_ptr<Reader> reader;
  try {
    reader = std::make_unique<Reader>(path);
  } catch (const McapError& e) {
    problems.push_back(e.what());
  }
  if (reader && reader->has_summary() && reader->statistics()) {
    complete = true;
    header = reader->header();
    schemas = reader->schemas();
    const Statistics& st = *reader->statistics();
    for (const auto& [id, c] : reader->channels()) {
      ChannelInfo info;
      info.channel = c;
      const Schema* s = reader->schema_of(c);
      info.type = s ? s->name : "(no schema)";
      auto it = st.channel_message_counts.find(id);
      info.count = it == st.channel_message_counts.end() ? 0 : it->second;
      channels[id] = info;
    }
    messages = st.message_count;
    start = st.message_start_time;
    end = st.message_end_time;
    chunks = st.chunk_count;
    for (const auto& ci : reader->chunk_indexes()) {
      ++compression_chunks[ci.compression.empty() ? "none" : ci.compression];
      compressed += ci.compressed_size;
      uncompressed += ci.uncompressed_size;
    }
    for (const auto& ai : reader->attachment_indexes()) attachments.emplace_back(ai.name, ai.data_size);
    metadata_count = reader->metadata_indexes().size();
  } else {
    // No summary (writer died, or damaged): count what a tolerant scan can read.
    ScanCallbacks cb;
    cb.on_header = [&](const Header& h) { header = h; };
    cb.on_schema = [&](const Schema& s) { schemas[s.id] = s; };
    cb.on_channel = [&](const Channel& c) {
      ChannelInfo& info = channels[c.id];
      info.channel = c;
      auto it = schemas.find(c.schema_id);
      info.type = it == schemas.end() ? "(no schema)" : it->second.name;
    };
    cb.on_message = [&](const Message& m) {
      ChannelInfo& info = channels[m.channel_id];
      if (messages == 0) start = end = m.log_time_ns;
      start = std::min(start, m.log_time_ns);
      end = std::max(end, m.log_time_ns);
      ++info.count;
      ++messages;
    };
    cb.on_chunk = [&](const std::string& compression, std::uint64_t c, std::uint64_t u) {
      ++compression_chunks[compression.empty() ? "none" : compression];
      compressed += c;
      uncompressed += u;
      ++chunks;
    };
    cb.on_attachment = [&](const Attachment& a) { attachments.emplace_back(a.name, a.data.size()); };
    cb.on_metadata = [&](const Metadata&) { ++metadata_count; };
    try {
      const ScanResult r = scan_file(path, cb, /*tolerant=*/true);
      problems.insert(problems.end(), r.problems.begin(), r.problems.end());
      complete = r.clean;
    } catch (const McapError& e) {
      err << "bag info: " << e.what() << "\n";
      return 2;
    }
  }
  std::uint64_t size = 0;
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    fseeko(f, 0, SEEK_END);
    size = static_cast<std::uint64_t>(ftello(f));
    std::fclose(f);
  }
  out << "file:         " << path << "\n";
  out << "size:         " << human_bytes(size) << " (" << size << " bytes)\n";
  out << "library:      " << (header.library.empty() ? "(none)" : header.library)
      << "   profile: " << (header.profile.empty() ? "(none)" : header.profile) << "\n";
  if (complete) {
    out << "state:        complete (indexed summary)\n";
  } else {
    out << "state:        INCOMPLETE: counts below are what could be read; run `bag recover` to rewrite it\n";
    for (const auto& pr : problems) out << "  problem:    " << pr << "\n";
  }
  out << "messages:     " << messages << "\n";
  if (messages > 0) {
    out << "start:        " << iso_time(start) << " (" << start << " ns)\n";
    out << "end:          " << iso_time(end) << " (" << end << " ns)\n";
    out << "duration:     " << std::fixed << std::setprecision(3) << (end - start) / 1e9 << " s\n";
  }
  out << "chunks:       " << chunks;
  if (!compression_chunks.empty()) {
    out << "   compression:";
    for (const auto& [c, n] : compression_chunks) out << " " << c << " x" << n;
    out << "   " << human_bytes(compressed) << " stored / " << human_bytes(uncompressed) << " raw";
    if (uncompressed) out << std::setprecision(2) << " (ratio " << double(compressed) / double(uncompressed) << ")";
  }
  out << "\n";
  out << "attachments:  " << attachments.size();
  for (const auto& [n, s] : attachments) out << "  " << n << " (" << human_bytes(s) << ")";
  out << "\n";
  out << "metadata:     " << metadata_count << "\n";
  out << "channels:     " << channels.size() << "\n";
  const double duration_s = (end - start) / 1e9;
  for (const auto& [id, info] : channels) {
    out << "  " << std::left << std::setw(28) << info.channel.topic << " " << std::setw(22) << info.type << " "
        << std::right << std::setw(8) << info.count << " msgs";
    if (duration_s > 0 && info.count > 1) out << std::fixed << std::setprecision(2) << "  " << info.count / duration_s << " Hz";
    out << "  [" << info.channel.message_encoding << "]\n";
    for (const auto& [k, v] : info.channel.metadata) out << "      " << k << ": " << v << "\n";
  }
  return complete ? 0 : 1;
}

// ---- recover

int cmd_recover(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {"-o", "--output", "--compression"});
  if (p.positional.size() != 1) throw UsageError("bag recover: expected one input FILE");
  const std::string& in = p.positional[0];
  std::string output = p.get("-o", p.get("--output"));
  if (output.empty()) {
    const auto dot = in.rfind(".mcap");
    output = (dot == std::string::npos ? in : in.substr(0, dot)) + ".recovered.mcap";
  }
  WriterOptions options;
  options.compression = parse_compression(p.get("--compression", "zstd"));
  const RecoverReport r = recover_file(in, output, options);
  out << "recovered " << r.messages << " messages from " << r.chunks << " complete chunks, " << r.attachments
      << " attachments, " << r.metadata << " metadata records into " << output << "\n";
  out << "input: " << (r.input_was_clean ? "was complete" : "was incomplete or damaged") << "; readable up to offset "
      << r.input_bytes_used << "\n";
  if (r.skipped_chunks) out << "skipped " << r.skipped_chunks << " corrupt chunks\n";
  if (r.dropped_messages) out << "dropped " << r.dropped_messages << " messages of unknown channels\n";
  for (const auto& pr : r.problems) out << "  problem: " << pr << "\n";
  (void)err;
  return 0;
}

// ---- diff

int cmd_diff(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {"--tolerance", "--rel-tolerance", "--ignore", "--topics", "--max-diffs"},
                              {"--integer-tolerance"});
  if (p.positional.size() != 2) throw UsageError("bag diff: expected two files A B");
  cdr::CompareOptions options;
  options.abs_tolerance = parse_number("--tolerance", p.get("--tolerance", "0"), 0);
  options.rel_tolerance = parse_number("--rel-tolerance", p.get("--rel-tolerance", "0"), 0);
  options.tolerance_for_integers = p.options.count("--integer-tolerance") > 0;
  const std::size_t max_diffs = static_cast<std::size_t>(parse_number("--max-diffs", p.get("--max-diffs", "10"), 1));
  options.max_differences = max_diffs;
  for (auto [it, end] = p.options.equal_range("--ignore"); it != end; ++it) {
    for (const auto& f : split_list(it->second)) options.ignore_fields.push_back(f);
  }
  std::set<std::string> only;
  for (auto [it, end] = p.options.equal_range("--topics"); it != end; ++it)
    for (const auto& t : split_list(it->second)) only.insert(t);

  Reader a(p.positional[0]);
  Reader b(p.positional[1]);
  std::map<std::string, const Channel*> ta, tb;
  for (const auto& [id, c] : a.channels()) ta[c.topic] = &c;
  for (const auto& [id, c] : b.channels()) tb[c.topic] = &c;
  std::set<std::string> topics;
  for (const auto& [t, c] : ta) topics.insert(t);
  for (const auto& [t, c] : tb) topics.insert(t);
  for (const auto& t : only)
    if (!topics.count(t)) throw UsageError("--topics: '" + t + "' is in neither file");

  std::size_t differing_topics = 0;
  for (const auto& topic : topics) {
    if (!only.empty() && !only.count(topic)) continue;
    auto ia = ta.find(topic), ib = tb.find(topic);
    if (ia == ta.end() || ib == tb.end()) {
      out << topic << ": only in " << (ia == ta.end() ? "B" : "A") << "\n";
      ++differing_topics;
      continue;
    }
    const Schema* sa = a.schema_of(*ia->second);
    const Schema* sb = b.schema_of(*ib->second);
    const std::string type_a = sa ? sa->name : "", type_b = sb ? sb->name : "";
    if (type_a != type_b) {
      out << topic << ": type differs: " << type_a << " vs " << type_b << "\n";
      ++differing_topics;
      continue;
    }
    const ChannelDecoder da = make_decoder(a, *ia->second);
    const ChannelDecoder db = make_decoder(b, *ib->second);
    const bool same_schema = sa && sb && sa->data == sb->data;
    const bool decode = da.root && db.root && same_schema;
    ReadOptions ra, rb;
    ra.topics = rb.topics = {topic};
    MessageIterator it_a = a.messages(ra), it_b = b.messages(rb);
    Message ma, mb;
    std::uint64_t na = 0, nb = 0, differing = 0, shown = 0;
    std::ostringstream details;
    while (true) {
      const bool has_a = it_a.next(ma);
      const bool has_b = it_b.next(mb);
      na += has_a;
      nb += has_b;
      if (!has_a || !has_b) {
        while (has_a && it_a.next(ma)) ++na;
        while (has_b && it_b.next(mb)) ++nb;
        break;
      }
      std::vector<cdr::Difference> diffs;
      if (decode) {
        try {
          diffs = cdr::compare_messages(*da.root, ma.data.data(), ma.data.size(), mb.data.data(), mb.data.size(), options);
        } catch (const cdr::CdrError& e) {
          diffs.push_back({"(message)", std::string("cannot decode: ") + e.what(), ""});
        }
      } else if (ma.data != mb.data) {
        diffs.push_back({"(bytes)", std::to_string(ma.data.size()) + " bytes", std::to_string(mb.data.size()) + " bytes"});
      }
      if (!diffs.empty()) {
        ++differing;
        for (const auto& d : diffs) {
          if (shown >= max_diffs) break;
          details << "    message " << (na - 1) << ": " << d.path << ": " << d.a << " vs " << d.b << "\n";
          ++shown;
        }
      }
    }
    const bool topic_differs = differing > 0 || na != nb;
    out << topic << " (" << type_a << "): " << na << " vs " << nb << " messages, " << differing << " differ"
        << (topic_differs ? "" : " -> same") << "\n";
    if (!decode) {
      out << "    compared byte by byte: "
          << (!same_schema ? std::string("the schema texts differ") : (da.problem.empty() ? db.problem : da.problem)) << "\n";
    }
    out << details.str();
    if (topic_differs) ++differing_topics;
  }
  out << (differing_topics ? std::to_string(differing_topics) + " topic(s) differ\n" : std::string("no differences\n"));
  (void)err;
  return differing_topics ? 1 : 0;
}

// ---- echo

int cmd_echo(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {"--topic", "--limit", "--max-elements"});
  if (p.positional.size() != 1) throw UsageError("bag echo: expected one FILE");
  const std::size_t limit = static_cast<std::size_t>(parse_number("--limit", p.get("--limit", "10"), 0));
  cdr::PrintOptions print;
  print.max_elements = static_cast<std::size_t>(parse_number("--max-elements", p.get("--max-elements", "16"), 0));
  Reader reader(p.positional[0]);
  ReadOptions ro;
  if (!p.get("--topic").empty()) ro.topics = split_list(p.get("--topic"));
  std::map<std::uint16_t, ChannelDecoder> decoders;
  MessageIterator it = reader.messages(ro);
  Message m;
  std::size_t n = 0;
  while (n < limit && it.next(m)) {
    const Channel& c = reader.channels().at(m.channel_id);
    auto d = decoders.find(m.channel_id);
    if (d == decoders.end()) d = decoders.emplace(m.channel_id, make_decoder(reader, c)).first;
    out << "--- " << c.topic << "  log_time " << m.log_time_ns << "  seq " << m.sequence << "  " << m.data.size()
        << " bytes\n";
    if (d->second.root) {
      try {
        cdr::print_message(*d->second.root, m.data.data(), m.data.size(), out, print);
      } catch (const cdr::CdrError& e) {
        out << "(cannot decode: " << e.what() << ")\n";
      }
    } else {
      out << "(not decoded: " << d->second.problem << ")\n";
    }
    ++n;
  }
  (void)err;
  return 0;
}

// ---- verify: strict scan + decode every message

int cmd_verify(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {});
  if (p.positional.size() != 1) throw UsageError("bag verify: expected one FILE");
  Reader reader(p.positional[0]);  // checks summary CRC and indexes
  std::map<std::uint16_t, ChannelDecoder> decoders;
  std::uint64_t messages = 0, decoded = 0;
  ScanCallbacks cb;
  cb.on_message = [&](const Message& m) {
    ++messages;
    auto d = decoders.find(m.channel_id);
    if (d == decoders.end()) d = decoders.emplace(m.channel_id, make_decoder(reader, reader.channels().at(m.channel_id))).first;
    if (!d->second.root) return;
    try {
      cdr::count_values(*d->second.root, m.data.data(), m.data.size());
      ++decoded;
    } catch (const cdr::CdrError& e) {
      throw McapError(reader.path() + ": message " + std::to_string(messages - 1) + " on '" +
                      reader.channels().at(m.channel_id).topic + "' does not decode: " + e.what());
    }
  };
  scan_file(reader.path(), cb, /*tolerant=*/false);
  if (reader.statistics() && reader.statistics()->message_count != messages)
    throw McapError(reader.path() + ": statistics say " + std::to_string(reader.statistics()->message_count) +
                    " messages, the data section holds " + std::to_string(messages));
  out << reader.path() << ": OK, " << messages << " messages, " << decoded << " decoded against their schema\n";
  (void)err;
  return 0;
}

// ---- snapshot: ask a recorder in snapshot mode to write its buffer

int cmd_snapshot(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const Parsed p = parse_args(args, 1, {});
  if (p.positional.size() != 1) throw UsageError("bag snapshot: expected the recorder's OUTPUT.mcap (or its .pid file)");
  std::string pid_file = p.positional[0];
  if (pid_file.size() < 4 || pid_file.compare(pid_file.size() - 4, 4, ".pid") != 0) pid_file += ".pid";
  std::ifstream in(pid_file);
  long pid = 0;
  if (!(in >> pid) || pid <= 1) {
    err << "bag snapshot: " << pid_file << ": no recorder in snapshot mode is running for it (no valid pid)\n";
    return 2;
  }
  if (::kill(static_cast<pid_t>(pid), SIGUSR1) != 0) {
    err << "bag snapshot: cannot signal recorder process " << pid << ": " << std::strerror(errno) << "\n";
    return 2;
  }
  out << "asked recorder process " << pid << " to write a snapshot\n";
  return 0;
}

}  // namespace

std::string bag_usage() {
  return "usage:\n"
         "  bag info FILE                      topics, types, counts, duration, size, compression\n"
         "  bag recover IN [-o OUT] [--compression none|zstd|lz4]\n"
         "                                     rewrite a file whose writer died (every complete chunk)\n"
         "  bag diff A B [--tolerance X] [--rel-tolerance X] [--integer-tolerance]\n"
         "               [--ignore FIELD[,FIELD]] [--topics T1,T2] [--max-diffs N]\n"
         "                                     compare topic by topic, field by field (exit 1 if different)\n"
         "  bag echo FILE [--topic T] [--limit N] [--max-elements N]\n"
         "  bag verify FILE                    strict check: CRCs, indexes, every message decodes\n"
         "  bag snapshot OUTPUT.mcap           make a recorder in snapshot mode write its buffer (SIGUSR1)\n";
}

int run_bag_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  try {
    if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
      (args.empty() ? err : out) << bag_usage();
      return args.empty() ? 2 : 0;
    }
    const std::string& cmd = args[0];
    if (cmd == "info") return cmd_info(args, out, err);
    if (cmd == "recover") return cmd_recover(args, out, err);
    if (cmd == "diff") return cmd_diff(args, out, err);
    if (cmd == "echo") return cmd_echo(args, out, err);
    if (cmd == "verify") return cmd_verify(args, out, err);
    if (cmd == "snapshot") return cmd_snapshot(args, out, err);
    throw UsageError("unknown bag command '" + cmd + "'");
  } catch (const UsageError& e) {
    err << "bag: " << e.what() << "\n" << bag_usage();
    return 2;
  } catch (const std::exception& e) {
    err << "bag " << args[0] << ": " << e.what() << "\n";
    return 2;
  }
}

std::string format_cdr_message(const std::string& type_name, const std::string& idl_text, const std::uint8_t* cdr,
                               std::size_t size, std::size_t max_elements) {
  const idl::Definitions defs = idl::Definitions::parse(idl_text, "schema " + type_name);
  const idl::StructDef* root = defs.find_struct(type_name);
  if (!root) throw std::runtime_error("schema does not define struct '" + type_name + "'");
  std::ostringstream out;
  cdr::PrintOptions options;
  options.max_elements = max_elements;
  cdr::print_message(*root, cdr, size, out, options);
  return out.str();
}

}  // namespace vacgrasp::mcap
