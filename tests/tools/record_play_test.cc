// `vacgrasp record` and `vacgrasp play` from the command line, around real
// graphs in other processes (loopback, private domains).
#include <gtest/gtest.h>

#include <csignal>
#include <thread>
#include <cstdlib>

#include "test_support.hpp"

using namespace vacgrasp::testing;

namespace {

std::string source_graph(int domain, int count) {
  return dds_header(domain) +
         // transient_local: a recorder that discovers the writer late still gets every sample.
         "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, durability: transient_local, depth: 50}}\n"
         "components:\n"
         "  - {id: src, plugin: test_source, params: {count: " + std::to_string(count) +
         ", rate_hz: 20}, outputs: {out: /nums}}\n";
}

TEST(RecordPlayCli, RecordsALiveTopicAndPlaysItBackToAnotherGraph) {
  TempDir dir("record_play_cli");
  const std::string bag = dir.file("nums.mcap");
  const std::string src_graph = dir.write("src.yaml", source_graph(151, 20));
  // --graph: the recorder takes the domain and the topics' QoS from the graph it records.
  BackgroundProcess recorder(vacgrasp_exe() + " record /nums -o " + bag + " --duration 8 --loopback --graph " + src_graph,
                             dir.file("record.log"));
  BackgroundProcess source(vacgrasp_exe() + " run " + src_graph + " --duration 6", dir.file("source.log"));
  EXPECT_EQ(source.wait(20), 0) << source.output();
  EXPECT_EQ(recorder.wait(20), 0) << recorder.output();
  const auto info = run_process(vacgrasp_exe() + " bag info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("/nums"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("vg::PointCloud"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("graph.yaml"), std::string::npos) << "the recorded graph is attached: " << info.output;

  // Play it into a consumer graph on another domain; the sink logs each seq.
  const std::string sink_graph = dir.write(
      "sink.yaml", dds_header(152) +
                       "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, durability: transient_local, depth: 50}}\n"
                       "components:\n  - {id: sink, plugin: test_sink, params: {output_file: " + dir.file("seq") +
                       "}, inputs: {in: /nums}}\n");
  BackgroundProcess consumer(vacgrasp_exe() + " run " + sink_graph + " --max-samples 20 --duration 30",
                             dir.file("consumer.log"));
  // The consumer process may start slowly on a loaded machine: the player waits for its reader.
  const auto play = run_process(vacgrasp_exe() + " play " + bag + " --rate 4 --wait-for-readers 20 --loopback --graph " + sink_graph);
  EXPECT_EQ(play.exit_code, 0) << play.output;
  EXPECT_EQ(consumer.wait(30), 0) << consumer.output();
  const auto seqs = read_lines(dir.file("seq"));
  ASSERT_EQ(seqs.size(), 20u) << consumer.output() << play.output;
  for (int i = 0; i < 20; ++i) EXPECT_EQ(seqs[i], std::to_string(i));
}

TEST(RecordPlayCli, BadArgumentsAreExplainedAndNothingRuns) {
  const auto r = run_process(vacgrasp_exe() + " record -o x.mcap --domain 153 --loopback");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("give topic names or --all"), std::string::npos) << r.output;
  const auto bad = run_process(vacgrasp_exe() + " play a.mcap --rate fast");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--rate: expected a number > 0, got 'fast'"), std::string::npos) << bad.output;
  const auto p = run_process(vacgrasp_exe() + " play /no/such/file.mcap --domain 153 --loopback");
  EXPECT_NE(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("/no/such/file.mcap"), std::string::npos) << p.output;
}

// record --graph takes the graph's whole DDS block: a recorder of a secure
// graph (dds.security, loopback interfaces) authenticates with the graph's
// identity and records its topics. Without the security block it would see
// nothing and record 0 messages. Domain 80; the PKI from make-test-certs.sh.
TEST(RecordPlayCli, RecordWithTheGraphOfASecureCellRecordsItsTopics) {
  TempDir dir("record_secure_graph");
  ASSERT_EQ(std::system(("command -v openssl >/dev/null && sh " VACGRASP_SOURCE_DIR "/deploy/security/make-test-certs.sh " +
                         dir.file("pki") + " node_a > " + dir.file("pki.log") + " 2>&1").c_str()),
            0) << read_file(dir.file("pki.log"));
  const std::string graph = dir.write(
      "secure.yaml",
      "dds:\n  domain_id: 80\n  interfaces: [127.0.0.1]\n  initial_peers: [127.0.0.1]\n  shared_memory: false\n"
      "  security: {identity_ca: pki/ca.pem, identity_certificate: pki/node_a.pem, private_key: pki/node_a.key,"
      " permissions_ca: pki/ca.pem, governance: pki/governance.p7s, permissions: pki/permissions.p7s}\n"
      "plugin_path: [" VACGRASP_TEST_PLUGIN_DIR "]\n"
      "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, durability: transient_local, depth: 50}}\n"
      "health: {enabled: false}\n"
      "components:\n"
      "  - {id: src, plugin: test_source, params: {count: 20, rate_hz: 10, wait_for_readers_s: 30}, outputs: {out: /nums}}\n");
  const std::string bag = dir.file("secure.mcap");
  BackgroundProcess recorder(vacgrasp_exe() + " record /nums -o " + bag + " --duration 15 --graph " + graph,
                             dir.file("record.log"));
  BackgroundProcess source(vacgrasp_exe() + " run " + graph + " --duration 12", dir.file("source.log"));
  EXPECT_EQ(source.wait(40), 0) << source.output();
  EXPECT_EQ(recorder.wait(40), 0) << recorder.output();
  const auto info = run_process(vacgrasp_exe() + " bag info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("/nums"), std::string::npos) << info.output;
  EXPECT_EQ(info.output.find("messages: 0"), std::string::npos) << info.output << recorder.output();
  EXPECT_NE(recorder.output().find("/nums (vg::PointCloud): received 20, written 20"), std::string::npos) << recorder.output();
}

// A recorder whose disk fills up (here: a file size limit, RLIMIT_FSIZE with
// SIGXFSZ ignored, so writes fail with EFBIG as they would with ENOSPC) stops
// with status 1, says so once, closes the file at its last complete chunk
// (which stays readable) and says how many messages were lost. Domain 81.
std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) n++;
  return n;
}

std::string fast_source_graph(int domain) {
  return dds_header(domain) +
         "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, depth: 100}}\n"
         "health: {enabled: false}\n"
         "components:\n"
         "  - {id: src, plugin: test_source, params: {count: 1000000, rate_hz: 1000, wait_for_readers_s: 30}, outputs: {out: /nums}}\n";
}

// `ulimit -f` counts 512-byte blocks in dash (Debian's sh).
std::string size_limited(const std::string& command, int blocks) {
  return "sh -c 'ulimit -f " + std::to_string(blocks) + "; trap \"\" XFSZ; exec " + command + "'";
}

TEST(RecordDiskFull, TheRecorderStopsNonZeroKeepsItsCompleteChunksAndSaysWhatWasLost) {
  TempDir dir("record_disk_full");
  const std::string bag = dir.file("full.mcap");
  BackgroundProcess source(vacgrasp_exe() + " run " + dir.write("src.yaml", fast_source_graph(81)) + " --duration 60",
                           dir.file("source.log"));
  BackgroundProcess recorder(size_limited(vacgrasp_exe() + " record /nums -o " + bag +
                                              " --loopback --domain 81 --duration 50 --chunk-size-kib 4 --flush-interval-ms 50",
                                          256),
                             dir.file("record.log"));
  EXPECT_EQ(recorder.wait(55), 1) << "0 after 50 s: the recorder ignored the full disk\n" << recorder.output();
  const std::string out = recorder.output();
  EXPECT_EQ(occurrences(out, "threw on"), 1u) << "the failure is said once:\n" << out;
  EXPECT_NE(out.find("File too large"), std::string::npos) << out;
  EXPECT_NE(out.find("ends at its last complete chunk ("), std::string::npos) << out;
  EXPECT_NE(out.find("messages lost to the write failure"), std::string::npos) << out;
  EXPECT_NE(out.find("the recording failed"), std::string::npos) << out;
  // What was kept reads back: every message of the complete chunks.
  const auto kept_at = out.find("ends at its last complete chunk (");
  ASSERT_NE(kept_at, std::string::npos);
  const std::uint64_t kept = std::stoull(out.substr(kept_at + std::string("ends at its last complete chunk (").size()));
  EXPECT_GT(kept, 0u) << out;
  const auto info = run_process(vacgrasp_exe() + " bag info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find(std::to_string(kept)), std::string::npos) << "bag info should count " << kept << ":\n"
                                                                       << info.output;
}

TEST(RecordDiskFull, AllWithAFirstChunkThatNeverFitsFails) {
  TempDir dir("record_disk_full_all");
  const std::string bag = dir.file("none.mcap");
  BackgroundProcess source(vacgrasp_exe() + " run " + dir.write("src.yaml", fast_source_graph(82)) + " --duration 60",
                           dir.file("source.log"));
  // Room for the file's header and schemas, not for one chunk of 200 ms of samples.
  BackgroundProcess recorder(size_limited(vacgrasp_exe() + " record --all -o " + bag +
                                              " --loopback --domain 82 --duration 50 --flush-interval-ms 200",
                                          24),
                             dir.file("record.log"));
  EXPECT_EQ(recorder.wait(55), 1) << recorder.output();
  EXPECT_NE(recorder.output().find("the recording failed"), std::string::npos) << recorder.output();
}

// `bag snapshot F` acts only on the live recorder of F (its control FIFO
// F.ctl): a pid file naming another process, or the leftover of a recorder
// killed with -9, is never acted on. Domain 83.
TEST(BagSnapshot, APidFileNamingAnotherProcessIsNeverSignalled) {
  TempDir dir("snapshot_pid");
  const std::string bag = dir.file("s.mcap");
  // A bystander whose pid is in s.mcap.pid (the shell execs sleep: same pid).
  BackgroundProcess bystander("sh -c 'echo $$ > " + bag + ".pid; exec sleep 60'", dir.file("sleep.log"));
  for (int i = 0; i < 100 && read_file(bag + ".pid").empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const pid_t pid = static_cast<pid_t>(std::atol(read_file(bag + ".pid").c_str()));
  ASSERT_GT(pid, 1);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // sleep has replaced the shell
  const auto snap = run_process(vacgrasp_exe() + " bag snapshot " + bag);
  EXPECT_EQ(snap.exit_code, 2) << snap.output;
  EXPECT_NE(snap.output.find("no recorder in snapshot mode is recording to it"), std::string::npos) << snap.output;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the bystander was signalled (status " << status << ")";
}

TEST(BagSnapshot, TheLeftoverOfARecorderKilledWithMinus9IsNotActedOn) {
  TempDir dir("snapshot_killed");
  const std::string bag = dir.file("s.mcap");
  BackgroundProcess source(vacgrasp_exe() + " run " + dir.write("src.yaml", fast_source_graph(83)) + " --duration 60",
                           dir.file("source.log"));
  BackgroundProcess recorder(vacgrasp_exe() + " record /nums --snapshot 5 -o " + bag + " --loopback --domain 83",
                             dir.file("record.log"));
  for (int i = 0; i < 300 && !fs::exists(bag + ".ctl"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::is_fifo(bag + ".ctl")) << recorder.output();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // a few samples in the buffer
  const auto live = run_process(vacgrasp_exe() + " bag snapshot " + bag);
  EXPECT_EQ(live.exit_code, 0) << live.output;
  EXPECT_NE(live.output.find("asked the recorder of " + bag + " to write a snapshot"), std::string::npos) << live.output;
  for (int i = 0; i < 100 && recorder.output().find("snapshot (vacgrasp bag snapshot) written") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_NE(recorder.output().find("snapshot (vacgrasp bag snapshot) written"), std::string::npos) << recorder.output();

  recorder.signal(SIGKILL);
  recorder.wait(10);
  ASSERT_TRUE(fs::is_fifo(bag + ".ctl")) << "kill -9 leaves the FIFO behind: this test is about that leftover";
  const auto stale = run_process(vacgrasp_exe() + " bag snapshot " + bag);
  EXPECT_EQ(stale.exit_code, 2) << stale.output;
  EXPECT_NE(stale.output.find("the recorder that made it is not running"), std::string::npos) << stale.output;
}

}  // namespace
