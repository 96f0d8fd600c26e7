#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/verify.hpp>
#include <vacgrasp/mcap/writer.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

std::vector<Message> write_file(const std::string& path, Compression compression, int count, std::uint64_t chunk_size) {
  WriterOptions options;
  options.compression = compression;
  options.chunk_size_bytes = chunk_size;
  Writer writer(path, options);
  const auto s1 = writer.add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
  const auto s2 = writer.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
  const auto c1 = writer.add_channel(s1, "/camera/cloud", "cdr", {{"qos.reliability", "reliable"}});
  const auto c2 = writer.add_channel(s2, "/gripper/status", "cdr");
  writer.write_attachment({1, 2, "graph.yaml", "application/yaml", "graph: {}\n"});
  std::vector<Message> out;
  for (int i = 0; i < count; ++i) {
    Message m;
    m.channel_id = i % 2 ? c1 : c2;
    m.sequence = static_cast<std::uint32_t>(i);
    m.log_time_ns = 1000 + static_cast<std::uint64_t>(i) * 1000;
    m.data = i % 2 ? vgtest::point_cloud_cdr(i, 20) : vgtest::vacuum_status_cdr(i, 1, -0.4);
    writer.write_message(m);
    out.push_back(m);
  }
  writer.close();
  return out;
}

// Messages that lie in chunks ending at or before `cut`.
std::size_t messages_in_complete_chunks(const Reader& reader, std::uint64_t cut) {
  std::size_t n = 0;
  for (const auto& ci : reader.chunk_indexes())
    if (ci.chunk_start_offset + ci.chunk_length <= cut)
      for (const auto& [ch, entries] : reader.read_message_indexes(ci)) n += entries.size();
  return n;
}

void expect_messages(const std::string& path, const std::vector<Message>& expected, std::size_t n) {
  Reader reader(path);  // strict: the recovered file must be valid
  ASSERT_TRUE(reader.has_summary());
  auto it = reader.messages();
  Message m;
  std::size_t i = 0;
  while (it.next(m)) {
    ASSERT_LT(i, n);
    EXPECT_EQ(m.sequence, expected[i].sequence);
    EXPECT_EQ(m.data, expected[i].data);
    ++i;
  }
  EXPECT_EQ(i, n);
}

class Recover : public ::testing::TestWithParam<Compression> {};

TEST_P(Recover, TruncationAtManyOffsetsKeepsEveryMessageOfEveryCompleteChunk) {
  vgtest::TempDir dir;
  const std::string full = dir.file("full.mcap");
  const auto messages = write_file(full, GetParam(), 120, 1500);
  const auto bytes = vgtest::read_bytes(full);
  Reader reference(full);
  ASSERT_GT(reference.chunk_indexes().size(), 10u);

  std::vector<std::uint64_t> cuts;
  for (std::uint64_t c = 8; c < bytes.size(); c += bytes.size() / 97 + 1) cuts.push_back(c);
  for (const auto& ci : reference.chunk_indexes()) {
    const std::uint64_t end = ci.chunk_start_offset + ci.chunk_length;
    cuts.insert(cuts.end(), {end - 1, end, end + 1, ci.chunk_start_offset + 9});
  }
  for (const std::uint64_t cut : cuts) {
    const std::string truncated = dir.file("cut.mcap");
    const std::string out = dir.file("out.mcap");
    vgtest::write_bytes(truncated, bytes, cut);
    const RecoverReport report = recover_file(truncated, out);
    const std::size_t expected = messages_in_complete_chunks(reference, cut);
    ASSERT_EQ(report.messages, expected) << "cut at " << cut;
    EXPECT_FALSE(report.input_was_clean);
    ASSERT_FALSE(report.problems.empty());
    EXPECT_NE(report.problems[0].find("offset "), std::string::npos) << report.problems[0];
    expect_messages(out, messages, expected);
  }
  // The untouched file recovers completely and says it was clean.
  const RecoverReport whole = recover_file(full, dir.file("whole.mcap"));
  EXPECT_TRUE(whole.input_was_clean);
  EXPECT_EQ(whole.messages, messages.size());
  EXPECT_EQ(whole.attachments, 1u);
}

INSTANTIATE_TEST_SUITE_P(Compressions, Recover, ::testing::Values(Compression::None, Compression::Zstd, Compression::Lz4),
                         [](const auto& info) { return std::string(info.param == Compression::None ? "none" : compression_name(info.param)); });

TEST(RecoverAfterKill, KilledWriterLosesAtMostTheLastFlushInterval) {
  vgtest::TempDir dir;
  const std::string path = dir.file("killed.mcap");
  const std::string schema = vgtest::schema_text("VacuumStatus.idl");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    WriterOptions options;
    options.chunk_size_bytes = 64 << 20;
    options.flush_interval_ms = 200;
    Writer writer(path, options);
    const auto s = writer.add_schema("vg::VacuumStatus", "omgidl", schema);
    const auto c = writer.add_channel(s, "/gripper/status", "cdr");
    for (std::uint32_t i = 0;; ++i) {
      const auto now = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
      const auto data = vgtest::vacuum_status_cdr(i, 1, -0.5);
      writer.write_message(c, i, now, now, data.data(), data.size());
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    _exit(0);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  const auto kill_time = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  waitpid(child, &status, 0);

  const RecoverReport report = recover_file(path, dir.file("rec.mcap"));
  ASSERT_GT(report.messages, 100u);
  Reader reader(dir.file("rec.mcap"));
  auto it = reader.messages();
  Message m;
  std::uint32_t expected_sequence = 0;
  std::uint64_t last_time = 0;
  while (it.next(m)) {
    EXPECT_EQ(m.sequence, expected_sequence++) << "recovered messages must be a gap-free prefix";
    last_time = m.log_time_ns;
  }
  EXPECT_EQ(expected_sequence, report.messages);
  EXPECT_GE(last_time + 1'000'000'000ull, kill_time) << "more than 1 s of data lost";
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const McapError& e) {
    EXPECT_TRUE(e.has_offset()) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an McapError";
  return {};
}

void read_everything(const std::string& path) {
  Reader reader(path);
  auto it = reader.messages();
  Message m;
  while (it.next(m)) {
  }
  for (const auto& ai : reader.attachment_indexes()) reader.read_attachment(ai);
}

TEST(McapErrors, ForeignFileIsRejectedAtOffsetZero) {
  vgtest::TempDir dir;
  const std::string path = dir.file("foreign.png");
  const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  vgtest::write_bytes(path, png, png.size());
  const std::string e = error_of([&] { Reader r(path); });
  EXPECT_NE(e.find("offset 0: not an MCAP file"), std::string::npos) << e;
  EXPECT_THROW(recover_file(path, dir.file("o.mcap")), McapError);
  vgtest::write_bytes(path, png, 3);
  EXPECT_NE(error_of([&] { Reader r(path); }).find("offset 0"), std::string::npos);
}

TEST(McapErrors, TruncatedFileNamesWhereItEnds) {
  vgtest::TempDir dir;
  const std::string full = dir.file("full.mcap");
  write_file(full, Compression::None, 40, 1000);
  const auto bytes = vgtest::read_bytes(full);
  const std::string cut = dir.file("cut.mcap");
  vgtest::write_bytes(cut, bytes, bytes.size() / 2);
  const std::string e = error_of([&] { Reader r(cut); });
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("offset "), std::string::npos) << e;
}

TEST(McapErrors, CorruptChunkIsReportedWithItsOffsetAndSkippedByRecover) {
  vgtest::TempDir dir;
  const std::string full = dir.file("full.mcap");
  const auto messages = write_file(full, Compression::None, 60, 1500);
  Reader reference(full);
  const ChunkIndex victim = reference.chunk_indexes()[2];
  auto bytes = vgtest::read_bytes(full);
  bytes[victim.chunk_start_offset + victim.chunk_length - 5] ^= 0x40;  // inside a message payload
  const std::string bad = dir.file("bad.mcap");
  vgtest::write_bytes(bad, bytes, bytes.size());
  const std::string e = error_of([&] { read_everything(bad); });
  EXPECT_NE(e.find("offset " + std::to_string(victim.chunk_start_offset) + ": chunk CRC mismatch"), std::string::npos) << e;

  const RecoverReport report = recover_file(bad, dir.file("rec.mcap"));
  EXPECT_EQ(report.skipped_chunks, 1u);
  std::size_t lost = 0;
  for (const auto& [ch, entries] : reference.read_message_indexes(victim)) lost += entries.size();
  EXPECT_EQ(report.messages, messages.size() - lost);
}

TEST(McapErrors, CorruptSummaryFailsWithTheSummaryOffset) {
  vgtest::TempDir dir;
  const std::string full = dir.file("full.mcap");
  write_file(full, Compression::Zstd, 30, 1000);
  auto bytes = vgtest::read_bytes(full);
  std::uint64_t summary_start = 0;
  const std::size_t footer = bytes.size() - 8 - 29;
  for (int k = 0; k < 8; ++k) summary_start |= std::uint64_t(bytes[footer + 9 + k]) << (8 * k);
  bytes[summary_start + 20] ^= 0x01;
  const std::string bad = dir.file("bad.mcap");
  vgtest::write_bytes(bad, bytes, bytes.size());
  const std::string e = error_of([&] { Reader r(bad); });
  EXPECT_NE(e.find("offset " + std::to_string(summary_start) + ": summary CRC mismatch"), std::string::npos) << e;
}

TEST(McapFuzz, RandomTruncationsAndByteFlipsGiveErrorsNeverCrashes) {
  vgtest::TempDir dir;
  const std::string full = dir.file("full.mcap");
  std::mt19937 rng(12345);
  for (Compression compression : {Compression::None, Compression::Zstd, Compression::Lz4}) {
    write_file(full, compression, 40, 700);
    const auto original = vgtest::read_bytes(full);
    for (int round = 0; round < 150; ++round) {
      auto bytes = original;
      std::size_t size = bytes.size();
      if (round % 3 == 0) size = std::uniform_int_distribution<std::size_t>(0, bytes.size())(rng);
      const int flips = std::uniform_int_distribution<int>(0, 4)(rng);
      for (int f = 0; f < flips && size > 0; ++f)
        bytes[std::uniform_int_distribution<std::size_t>(0, size - 1)(rng)] ^=
            static_cast<std::uint8_t>(1u << std::uniform_int_distribution<int>(0, 7)(rng));
      const std::string bad = dir.file("fuzz.mcap");
      vgtest::write_bytes(bad, bytes, size);
      try {
        read_everything(bad);
      } catch (const McapError& e) {
        EXPECT_NE(std::string(e.what()).find("offset "), std::string::npos) << e.what();
      }
      try {
        recover_file(bad, dir.file("fuzz_out.mcap"));
        read_everything(dir.file("fuzz_out.mcap"));  // whatever recover writes must be valid
      } catch (const McapError& e) {
        // only a file with a damaged leading magic may be refused
        EXPECT_NE(std::string(e.what()).find("offset 0"), std::string::npos) << e.what();
      }
    }
  }
}


// Issue 14 item 13: whatever recover writes passes verify (the strict check),
// over 1000 mutated recordings (bytes flipped, overwritten, cut), with and
// without compression and CRCs.
TEST(McapRecover, RecoveredFileAlwaysPassesVerifyOverAThousandMutations) {
  const std::string dir = ::testing::TempDir();
  const std::string good_plain = dir + "mut_good_plain.mcap", good_zstd = dir + "mut_good_zstd.mcap";
  write_file(good_plain, Compression::None, 24, 2000);
  write_file(good_zstd, Compression::Zstd, 24, 2000);
  const std::vector<std::uint8_t> sources[2] = {vgtest::read_bytes(good_plain), vgtest::read_bytes(good_zstd)};
  std::mt19937 rng(14);
  int recovered = 0, refused = 0;
  std::vector<std::string> failures;
  for (int i = 0; i < 1000; ++i) {
    std::vector<std::uint8_t> bytes = sources[i % 2];
    const int kind = static_cast<int>(rng() % 4);
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = rng() % bytes.size();
      if (kind == 0) bytes[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));  // a bit flip
      if (kind == 1) bytes[at] = static_cast<std::uint8_t>(rng());               // a byte overwritten
      if (kind == 2) bytes[at] = 0;                                               // a byte zeroed
    }
    if (kind == 3 || rng() % 3 == 0) bytes.resize(8 + rng() % (bytes.size() - 8));  // cut
    const std::string in = dir + "mut_in.mcap", out = dir + "mut_out.mcap";
    vgtest::write_bytes(in, bytes, bytes.size());
    try {
      recover_file(in, out);
    } catch (const McapError&) {
      ++refused;  // not an MCAP file any more (the magic was hit): nothing written
      continue;
    }
    ++recovered;
    try {
      verify_file(out);
    } catch (const McapError& e) {
      if (failures.size() < 5) failures.push_back("mutation " + std::to_string(i) + ": " + e.what());
      vgtest::write_bytes(dir + "mut_fail_" + std::to_string(i) + ".mcap", bytes, bytes.size());
    }
  }
  std::string text;
  for (const auto& f : failures) text += f + "\n";
  EXPECT_TRUE(failures.empty()) << text;
  EXPECT_GT(recovered, 900) << refused << " refused";
}

}  // namespace
