// vacgrasp bag info | recover | diff | echo | verify | snapshot: MCAP
// recordings without DDS. Exit codes: 0 fine, 1 differences found / file
// damaged, 2 usage error or unreadable input.
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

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

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/cdr/idl.hpp>
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/verify.hpp>

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp::cli {

namespace {

using namespace vacgrasp::mcap;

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

// The options of every sub-command (CLI11 fills the selected one's).
struct BagArgs {
  std::vector<std::string> files;
  std::string output, compression = "zstd";
  double tolerance = 0, rel_tolerance = 0;
  bool integer_tolerance = false;
  std::vector<std::string> ignore, topics;
  std::size_t max_diffs = 10, limit = 10, max_elements = 16;
  std::string topic;
  std::string format = "text";
};

// ---- info

int cmd_info(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 1) throw UsageError("bag info: expected one FILE");
  const std::string& path = p.files[0];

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

int cmd_recover(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 1) throw UsageError("bag recover: expected one input FILE");
  const std::string& in = p.files[0];
  std::string output = p.output;
  if (output.empty()) {
    const auto dot = in.rfind(".mcap");
    output = (dot == std::string::npos ? in : in.substr(0, dot)) + ".recovered.mcap";
  }
  WriterOptions options;
  options.compression = parse_compression(p.compression);
  const RecoverReport r = recover_file(in, output, options);
  out << "recovered " << r.messages << " messages from " << r.chunks << " complete chunks, " << r.attachments
      << " attachments, " << r.metadata << " metadata records into " << output << "\n";
  out << "input: " << (r.input_was_clean ? "was complete" : "was incomplete or damaged") << "; readable up to offset "
      << r.input_bytes_used << "\n";
  if (r.skipped_chunks) out << "skipped " << r.skipped_chunks << " corrupt chunks\n";
  if (r.dropped_messages)
    out << "dropped " << r.dropped_messages << " messages (of unknown channels, or not decoding against their schema)\n";
  for (const auto& pr : r.problems) out << "  problem: " << pr << "\n";
  (void)err;
  return 0;
}

// ---- diff

int cmd_diff(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 2) throw UsageError("bag diff: expected two files A B");
  cdr::CompareOptions options;
  options.abs_tolerance = p.tolerance;
  options.rel_tolerance = p.rel_tolerance;
  options.tolerance_for_integers = p.integer_tolerance;
  const std::size_t max_diffs = p.max_diffs;
  options.max_differences = max_diffs;
  options.ignore_fields = split_commas(p.ignore);
  std::set<std::string> only;
  for (const auto& t : split_commas(p.topics)) only.insert(t);

  Reader a(p.files[0]);
  Reader b(p.files[1]);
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

int cmd_echo(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 1) throw UsageError("bag echo: expected one FILE");
  const std::size_t limit = p.limit;
  cdr::PrintOptions print;
  print.max_elements = p.max_elements;
  print.style = p.format == "json" ? cdr::Style::Json : cdr::Style::Yaml;
  Reader reader(p.files[0]);
  ReadOptions ro;
  if (!p.topic.empty()) ro.topics = split_commas(p.topic);
  std::map<std::uint16_t, ChannelDecoder> decoders;
  MessageIterator it = reader.messages(ro);
  Message m;
  std::size_t n = 0;
  while (n < limit && it.next(m)) {
    const Channel& c = reader.channels().at(m.channel_id);
    auto d = decoders.find(m.channel_id);
    if (d == decoders.end()) d = decoders.emplace(m.channel_id, make_decoder(reader, c)).first;
    if (print.style == cdr::Style::Yaml)
      out << "--- " << c.topic << "  log_time " << m.log_time_ns << "  seq " << m.sequence << "  " << m.data.size()
          << " bytes\n";
    if (d->second.root) {
      try {
        cdr::print_message(*d->second.root, m.data.data(), m.data.size(), out, print);
        if (print.style == cdr::Style::Json) out << "\n";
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

int cmd_verify(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 1) throw UsageError("bag verify: expected one FILE");
  const VerifyReport r = verify_file(p.files[0]);
  out << p.files[0] << ": OK, " << r.messages << " messages, " << r.decoded << " decoded against their schema\n";
  (void)err;
  return 0;
}

// ---- snapshot: ask a recorder in snapshot mode to write its buffer

int cmd_snapshot(const BagArgs& p, std::ostream& out, std::ostream& err) {
  if (p.files.size() != 1) throw UsageError("bag snapshot: expected the recorder's OUTPUT.mcap (or its .ctl FIFO)");
  std::string fifo = p.files[0];
  if (fifo.size() < 4 || fifo.compare(fifo.size() - 4, 4, ".ctl") != 0) fifo += ".ctl";
  // The recorder's control FIFO, never a pid: opening it for writing succeeds
  // only while that recorder has it open, so nothing else is ever signalled.
  struct stat st {};
  if (::lstat(fifo.c_str(), &st) != 0) {
    err << "bag snapshot: " << fifo << ": no recorder in snapshot mode is recording to it (no control FIFO)\n";
    return 2;
  }
  if (!S_ISFIFO(st.st_mode)) {
    err << "bag snapshot: " << fifo << " is not a recorder's control FIFO; nothing was asked\n";
    return 2;
  }
  const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    err << "bag snapshot: " << fifo << ": "
        << (errno == ENXIO ? "the recorder that made it is not running (killed?); nothing was asked"
                           : std::string("cannot open: ") + std::strerror(errno))
        << "\n";
    return 2;
  }
  const char command[] = "snapshot\n";
  const bool sent = ::write(fd, command, sizeof command - 1) == static_cast<ssize_t>(sizeof command - 1);
  ::close(fd);
  if (!sent) {
    err << "bag snapshot: " << fifo << ": write failed: " << std::strerror(errno) << "\n";
    return 2;
  }
  out << "asked the recorder of " << fifo.substr(0, fifo.size() - 4) << " to write a snapshot\n";
  return 0;
}

}  // namespace

int bag_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  BagArgs a;
  CLI::App app("inspect, recover and compare MCAP recordings (no DDS needed)", "vacgrasp bag");
  app.require_subcommand(0, 1);
  using Handler = int (*)(const BagArgs&, std::ostream&, std::ostream&);
  std::vector<std::pair<CLI::App*, Handler>> subs;
  CLI::App* info = app.add_subcommand("info", "topics, types, counts, duration, size, compression");
  info->add_option("FILE", a.files, "the recording");
  subs.emplace_back(info, cmd_info);
  CLI::App* recover = app.add_subcommand("recover", "rewrite a file whose writer died (every complete chunk)");
  recover->add_option("IN", a.files, "the damaged recording");
  recover->add_option("-o,--output", a.output, "the new file (default IN.recovered.mcap)")->type_name("OUT");
  recover->add_option("--compression", a.compression, "of the new file (default zstd)")->type_name("none|zstd|lz4");
  subs.emplace_back(recover, cmd_recover);
  CLI::App* diff = app.add_subcommand("diff", "compare topic by topic, field by field (exit 1 if different)");
  diff->add_option("FILES", a.files, "A B");
  diff->add_option("--tolerance", a.tolerance, "absolute tolerance of floats")->check(number_at_least(0))->type_name("X");
  diff->add_option("--rel-tolerance", a.rel_tolerance, "relative tolerance of floats")
      ->check(number_at_least(0))->type_name("X");
  diff->add_flag("--integer-tolerance", a.integer_tolerance, "apply the tolerances to integers too");
  diff->add_option("--ignore", a.ignore, "fields not compared, e.g. header.stamp")
      ->allow_extra_args(false)->type_name("FIELD[,FIELD]");
  diff->add_option("--topics", a.topics, "compare only these topics")->allow_extra_args(false)->type_name("T1,T2");
  diff->add_option("--max-diffs", a.max_diffs, "differences shown per topic (default 10)")
      ->check(number_at_least(1))->type_name("N");
  subs.emplace_back(diff, cmd_diff);
  CLI::App* echo = app.add_subcommand("echo", "print the messages, decoded from the schemas in the file");
  echo->add_option("FILE", a.files, "the recording");
  echo->add_option("--topic", a.topic, "only these topics")->type_name("T[,T]");
  echo->add_option("--limit", a.limit, "messages printed (default 10)")->check(number_at_least(0))->type_name("N");
  echo->add_option("--max-elements", a.max_elements, "items of each sequence shown (default 16, 0 = all)")
      ->check(number_at_least(0))->type_name("N");
  echo->add_option("--format", a.format, "text (default) or json (one line per message)")->check(one_of({"text", "json"}));
  subs.emplace_back(echo, cmd_echo);
  CLI::App* verify = app.add_subcommand("verify", "strict check: CRCs, indexes, every message decodes");
  verify->add_option("FILE", a.files, "the recording");
  subs.emplace_back(verify, cmd_verify);
  CLI::App* snapshot = app.add_subcommand("snapshot", "make a recorder in snapshot mode write its buffer (through its control FIFO OUTPUT.ctl)");
  snapshot->add_option("OUTPUT", a.files, "the recorder's OUTPUT.mcap (or its .ctl FIFO)");
  subs.emplace_back(snapshot, cmd_snapshot);
  try {
    if (!args.empty() && !args[0].empty() && args[0][0] != '-' && !has_subcommand(app, args[0]))
      throw UsageError("unknown bag command '" + args[0] + "'");
    if (!parse_args(app, args, out)) return 0;
    if (app.get_subcommands().empty()) {
      if (args.empty()) {
        err << app.help();
        return 2;
      }
      throw UsageError("unknown bag command '" + args[0] + "'");
    }
    for (const auto& [sub, handler] : subs)
      if (sub->parsed()) return handler(a, out, err);
  } catch (const UsageError& e) {
    return usage_error(err, "bag", e.what());
  } catch (const std::exception& e) {
    err << "vacgrasp bag " << args[0] << ": " << e.what() << "\n";
    return 2;
  }
  return 2;
}

}  // namespace vacgrasp::cli
