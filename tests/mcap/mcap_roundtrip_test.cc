#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/writer.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

struct Written {
  std::vector<Message> messages;
  Attachment attachment;
  Metadata metadata;
};

// Two channels with interleaved messages, one attachment, one metadata record.
Written write_sample(const std::string& path, WriterOptions options, int count = 200) {
  Written w;
  Writer writer(path, options);
  const std::uint16_t s_cloud = writer.add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
  const std::uint16_t s_vac = writer.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
  const std::uint16_t c_cloud =
      writer.add_channel(s_cloud, "/camera/cloud", "cdr", {{"qos.reliability", "reliable"}, {"qos.history", "keep_all"}});
  const std::uint16_t c_vac = writer.add_channel(s_vac, "/gripper/status", "cdr", {{"qos.reliability", "best_effort"}});
  w.attachment = {5, 6, "graph.yaml", "application/yaml", "nodes:\n  - id: recorder\n"};
  writer.write_attachment(w.attachment);
  w.metadata = {"cell", {{"name", "cell-a"}, {"camera", "kinect"}}};
  writer.write_metadata(w.metadata);
  for (int i = 0; i < count; ++i) {
    Message m;
    const bool cloud = i % 3 == 0;
    m.channel_id = cloud ? c_cloud : c_vac;
    m.sequence = static_cast<std::uint32_t>(i);
    m.log_time_ns = 1'000'000'000ull + static_cast<std::uint64_t>(i) * 10'000'000ull;
    m.publish_time_ns = m.log_time_ns - 5;
    m.data = cloud ? vgtest::point_cloud_cdr(i, 50 + i) : vgtest::vacuum_status_cdr(i, 2, -0.5 - 0.001 * i);
    writer.write_message(m);
    w.messages.push_back(m);
  }
  writer.close();
  return w;
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryRecordTypeComesBackUnchanged) {
  vgtest::TempDir dir;
  const std::string path = dir.file("rt.mcap");
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size_bytes = 8 * 1024;  // many chunks
  const Written w = write_sample(path, options);

  Reader reader(path);
  ASSERT_TRUE(reader.has_summary());
  EXPECT_EQ(reader.header().library, "vacgrasp-mcap");
  ASSERT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.schemas().at(1).name, "vg::PointCloud");
  EXPECT_EQ(reader.schemas().at(1).encoding, "omgidl");
  EXPECT_EQ(reader.schemas().at(1).data, vgtest::schema_text("PointCloud.idl"));
  ASSERT_EQ(reader.channels().size(), 2u);
  EXPECT_EQ(reader.channels().at(1).metadata.at("qos.history"), "keep_all");
  EXPECT_EQ(reader.channels().at(2).message_encoding, "cdr");
  ASSERT_TRUE(reader.statistics());
  EXPECT_EQ(reader.statistics()->message_count, w.messages.size());
  EXPECT_EQ(reader.statistics()->channel_message_counts.at(1), 67u);
  EXPECT_EQ(reader.statistics()->channel_message_counts.at(2), 133u);
  EXPECT_EQ(reader.statistics()->chunk_count, reader.chunk_indexes().size());
  EXPECT_GT(reader.chunk_indexes().size(), 5u);
  for (const auto& ci : reader.chunk_indexes()) EXPECT_EQ(ci.compression, compression_name(GetParam()));

  ASSERT_EQ(reader.attachment_indexes().size(), 1u);
  const Attachment a = reader.read_attachment(reader.attachment_indexes()[0]);
  EXPECT_EQ(a.name, w.attachment.name);
  EXPECT_EQ(a.media_type, w.attachment.media_type);
  EXPECT_EQ(a.data, w.attachment.data);
  EXPECT_EQ(a.log_time_ns, 5u);
  ASSERT_EQ(reader.metadata_indexes().size(), 1u);
  EXPECT_EQ(reader.read_metadata(reader.metadata_indexes()[0]).metadata, w.metadata.metadata);

  // Indexed reading, in log-time order.
  MessageIterator it = reader.messages();
  Message m;
  std::size_t n = 0;
  while (it.next(m)) {
    ASSERT_LT(n, w.messages.size());
    const Message& e = w.messages[n];
    EXPECT_EQ(m.channel_id, e.channel_id);
    EXPECT_EQ(m.sequence, e.sequence);
    EXPECT_EQ(m.log_time_ns, e.log_time_ns);
    EXPECT_EQ(m.publish_time_ns, e.publish_time_ns);
    EXPECT_EQ(m.data, e.data) << "message " << n;
    ++n;
  }
  EXPECT_EQ(n, w.messages.size());

  // Linear scan sees the same.
  std::size_t scanned = 0, attachments = 0, metadata = 0;
  ScanCallbacks cb;
  cb.on_message = [&](const Message& msg) {
    EXPECT_EQ(msg.data, w.messages[scanned].data);
    ++scanned;
  };
  cb.on_attachment = [&](const Attachment&) { ++attachments; };
  cb.on_metadata = [&](const Metadata&) { ++metadata; };
  const ScanResult r = scan_file(path, cb);
  EXPECT_TRUE(r.clean);
  EXPECT_EQ(scanned, w.messages.size());
  EXPECT_EQ(attachments, 1u);
  EXPECT_EQ(metadata, 1u);
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::None, Compression::Zstd, Compression::Lz4),
                         [](const auto& info) { return std::string(info.param == Compression::None ? "none" : compression_name(info.param)); });

TEST(McapIndexes, MessageIndexesPointAtTheirMessagesAndChunkIndexesCoverTheirTimes) {
  vgtest::TempDir dir;
  const std::string path = dir.file("idx.mcap");
  WriterOptions options;
  options.compression = Compression::Zstd;
  options.chunk_size_bytes = 4096;
  write_sample(path, options, 120);
  Reader reader(path);
  std::size_t total = 0;
  for (const auto& ci : reader.chunk_indexes()) {
    const auto records = reader.read_chunk_records(ci);
    EXPECT_EQ(records.size(), ci.uncompressed_size);
    const auto indexes = reader.read_message_indexes(ci);
    ASSERT_EQ(indexes.size(), ci.message_index_offsets.size());
    for (const auto& [channel, entries] : indexes) {
      ASSERT_FALSE(entries.empty());
      for (const auto& [time, offset] : entries) {
        ASSERT_LT(offset + 31, records.size());
        EXPECT_EQ(records[offset], 0x05) << "index must point at a Message record";
        std::uint16_t ch = records[offset + 9] | (records[offset + 10] << 8);
        std::uint64_t t = 0;
        for (int k = 0; k < 8; ++k) t |= std::uint64_t(records[offset + 15 + k]) << (8 * k);
        EXPECT_EQ(ch, channel);
        EXPECT_EQ(t, time);
        EXPECT_GE(time, ci.message_start_time);
        EXPECT_LE(time, ci.message_end_time);
        ++total;
      }
    }
  }
  EXPECT_EQ(total, 120u);
}

TEST(McapReading, TopicAndTimeFiltersReturnExactlyTheMatchingMessages) {
  vgtest::TempDir dir;
  const std::string path = dir.file("filter.mcap");
  WriterOptions options;
  options.chunk_size_bytes = 2048;
  const Written w = write_sample(path, options, 150);
  Reader reader(path);
  ReadOptions ro;
  ro.topics = {"/gripper/status"};
  ro.start_time_ns = 1'200'000'000ull;
  ro.end_time_ns = 1'800'000'000ull;
  std::size_t expected = 0;
  for (const auto& m : w.messages)
    if (m.channel_id == 2 && m.log_time_ns >= ro.start_time_ns && m.log_time_ns <= ro.end_time_ns) ++expected;
  auto it = reader.messages(ro);
  Message m;
  std::size_t n = 0;
  while (it.next(m)) {
    EXPECT_EQ(m.channel_id, 2);
    EXPECT_GE(m.log_time_ns, ro.start_time_ns);
    EXPECT_LE(m.log_time_ns, ro.end_time_ns);
    ++n;
  }
  EXPECT_EQ(n, expected);
  EXPECT_GT(n, 0u);
}

TEST(McapReading, OutOfOrderLogTimesComeBackSortedAcrossOverlappingChunks) {
  vgtest::TempDir dir;
  const std::string path = dir.file("ooo.mcap");
  WriterOptions options;
  options.chunk_size_bytes = 300;
  {
    Writer writer(path, options);
    const auto s = writer.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
    const auto c = writer.add_channel(s, "/s", "cdr");
    for (int i = 0; i < 60; ++i) {
      const std::uint64_t t = static_cast<std::uint64_t>((i * 37) % 60) * 1000 + 1;
      const auto data = vgtest::vacuum_status_cdr(i, 0, 0);
      writer.write_message(c, i, t, t, data.data(), data.size());
    }
  }
  Reader reader(path);
  auto it = reader.messages();
  Message m;
  std::uint64_t last = 0;
  int n = 0;
  while (it.next(m)) {
    EXPECT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    ++n;
  }
  EXPECT_EQ(n, 60);
}

TEST(McapWriter, ChunkIsFlushedToTheOsWithinTheFlushInterval) {
  vgtest::TempDir dir;
  const std::string path = dir.file("flush.mcap");
  WriterOptions options;
  options.chunk_size_bytes = 64 << 20;  // never full
  options.flush_interval_ms = 100;
  Writer writer(path, options);
  const auto s = writer.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
  const auto c = writer.add_channel(s, "/s", "cdr");
  const auto data = vgtest::vacuum_status_cdr(1, 0, 0);
  writer.write_message(c, 0, 1, 1, data.data(), data.size());
  const auto before = std::filesystem::file_size(path);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  writer.poll();
  const auto after = std::filesystem::file_size(path);
  EXPECT_GT(after, before + data.size()) << "the chunk must be on disk after the interval, without close()";
  // The file is readable as a crashed recording at this point.
  std::size_t messages = 0;
  ScanCallbacks cb;
  cb.on_message = [&](const Message&) { ++messages; };
  const ScanResult r = scan_file(path, cb, /*tolerant=*/true);
  EXPECT_EQ(messages, 1u);
  EXPECT_FALSE(r.clean);
}

TEST(McapWriter, BadArgumentsAreRejectedWithTheirName) {
  vgtest::TempDir dir;
  WriterOptions options;
  options.chunk_size_bytes = 0;
  try {
    Writer w(dir.file("x.mcap"), options);
    FAIL() << "expected an error";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("chunk_size_bytes"), std::string::npos);
  }
  Writer w(dir.file("y.mcap"));
  const std::uint8_t byte = 0;
  EXPECT_THROW(w.write_message(7, 0, 0, 0, &byte, 1), McapError);
  EXPECT_THROW(w.add_channel(9, "/t", "cdr"), McapError);
  EXPECT_THROW(Writer(dir.file("no/such/dir/z.mcap")), McapError);
}

TEST(McapSplit, SplitBySizeAndByDurationLosesNoMessage) {
  for (int mode = 0; mode < 2; ++mode) {
    vgtest::TempDir dir;
    SplitOptions split;
    if (mode == 0) split.max_file_bytes = 40 * 1024;
    else split.max_duration_ns = 300'000'000;  // 0.3 s of log time
    WriterOptions options;
    options.chunk_size_bytes = 8192;
    RotatingWriter writer(dir.file("run.mcap"), options, split);
    const auto s = writer.add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
    const auto c = writer.add_channel(s, "/camera/cloud", "cdr", {{"qos.reliability", "reliable"}});
    writer.write_attachment({0, 0, "graph.yaml", "application/yaml", "x: 1\n"});
    const int count = 300;
    for (int i = 0; i < count; ++i) {
      const auto data = vgtest::point_cloud_cdr(i, 40);
      writer.write_message(c, i, 1'000'000'000ull + i * 10'000'000ull, 0, data.data(), data.size());
    }
    writer.close();
    ASSERT_GT(writer.files().size(), 3u) << "mode " << mode;
    EXPECT_EQ(writer.files()[0], dir.file("run_000.mcap"));
    std::vector<std::uint32_t> sequences;
    for (const auto& f : writer.files()) {
      Reader reader(f);
      ASSERT_TRUE(reader.has_summary());
      EXPECT_EQ(reader.attachment_indexes().size(), 1u) << "attachments are repeated in each piece";
      EXPECT_EQ(reader.channels().at(c).metadata.at("qos.reliability"), "reliable");
      if (mode == 0) {
        EXPECT_LE(std::filesystem::file_size(f), 40u * 1024 + 4096) << f;
      }
      auto it = reader.messages();
      Message m;
      std::uint64_t first = 0, last = 0;
      bool any = false;
      while (it.next(m)) {
        if (!any) first = m.log_time_ns;
        any = true;
        last = m.log_time_ns;
        sequences.push_back(m.sequence);
      }
      if (mode == 1) {
        EXPECT_LT(last - first, 300'000'000ull);
      }
    }
    ASSERT_EQ(sequences.size(), static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) EXPECT_EQ(sequences[i], static_cast<std::uint32_t>(i));
  }
}

TEST(McapWriter, MessagesLargerThanAChunkGetAChunkOfTheirOwnWithValidCrcs) {
  vgtest::TempDir dir;
  const std::string path = dir.file("big.mcap");
  WriterOptions options;
  options.chunk_size_bytes = 2000;
  std::vector<std::vector<std::uint8_t>> sent;
  {
    Writer writer(path, options);
    const auto s = writer.add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
    const auto c = writer.add_channel(s, "/camera/cloud", "cdr");
    for (int i = 0; i < 30; ++i) {
      sent.push_back(vgtest::point_cloud_cdr(i, i % 3 == 0 ? 400 : 20));  // 4.8 kB or 300 B
      writer.write_message(c, i, 100 + i, 0, sent.back().data(), sent.back().size());
    }
  }
  std::size_t n = 0;
  ScanCallbacks cb;
  cb.on_message = [&](const Message& m) { EXPECT_EQ(m.data, sent[n++]); };
  EXPECT_TRUE(scan_file(path, cb).clean);  // strict: chunk CRCs, order, footer
  EXPECT_EQ(n, sent.size());
  Reader reader(path);
  std::size_t single = 0;
  for (const auto& ci : reader.chunk_indexes()) {
    const auto indexes = reader.read_message_indexes(ci);
    if (ci.uncompressed_size > options.chunk_size_bytes) {
      ++single;
      ASSERT_EQ(indexes.size(), 1u);
      EXPECT_EQ(indexes.begin()->second.size(), 1u);
    }
  }
  EXPECT_EQ(single, 10u);
  auto it = reader.messages();
  Message m;
  n = 0;
  while (it.next(m)) EXPECT_EQ(m.data, sent[n++]);
  EXPECT_EQ(n, sent.size());
}

TEST(McapWriter, EmptyFileIsValidAndHasZeroMessages) {
  vgtest::TempDir dir;
  { Writer w(dir.file("e.mcap")); }
  Reader reader(dir.file("e.mcap"));
  EXPECT_TRUE(reader.has_summary());
  ASSERT_TRUE(reader.statistics());
  EXPECT_EQ(reader.statistics()->message_count, 0u);
  Message m;
  auto it = reader.messages();
  EXPECT_FALSE(it.next(m));
}

}  // namespace
