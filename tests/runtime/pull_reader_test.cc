// Pull readers (Transport::create_pull_reader): a sample of a writer of this
// process is copied out of the middleware on the thread that takes it, not on
// the writer's thread inside write(); a notice the consumer's queue drops drops
// the oldest waiting sample. Fast DDS and Cyclone DDS, one participant each
// test, loopback, DDS domain 230 (this file's only id).
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <vacgrasp/runtime/transport.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <new>
#include <thread>

namespace {

using vacgrasp::testing::tagged_cdr_sample;
using vacgrasp::testing::wait_until;

// Large allocations (a sample's bytes; nothing else here is that large) per
// thread: where a sample is copied is where its buffer is allocated.
constexpr std::size_t kLarge = 1 << 20;
thread_local std::size_t t_large_allocations = 0;

// Not inlined into operator new: GCC would otherwise pair the malloc it sees
// with the (default, std::free) operator delete and warn of a mismatch.
__attribute__((noinline)) void* counted_malloc(std::size_t n) {
  if (n >= kLarge) ++t_large_allocations;
  return std::malloc(n == 0 ? 1 : n);
}

}  // namespace

void* operator new(std::size_t n) {
  if (void* p = counted_malloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// The default operator delete (libstdc++) frees with std::free: it stays.

namespace {

using namespace vacgrasp;

constexpr int kDomain = 230;

TransportConfig loopback(const std::string& middleware) {
  TransportConfig c;
  c.middleware = middleware;
  c.domain_id = kDomain;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.participant_name = "pull_reader_test";
  return c;
}

// Large allocations on this thread while `write` runs.
template <class Write>
std::size_t large_allocations_in(Write write) {
  const std::size_t before = t_large_allocations;
  write();
  return t_large_allocations - before;
}

class PullReader : public ::testing::TestWithParam<std::string> {};

TEST_P(PullReader, TheSampleIsCopiedOnTheTakingThreadNotInTheWritersWrite) {
  auto transport = make_transport(loopback(GetParam()));
  const std::string topic = "/pull/cloud_" + GetParam();
  QosSpec q;  // reliable, volatile, keep_last 5
  auto writer = transport->create_writer(topic, "vg::PointCloud", q);
  const auto sample = tagged_cdr_sample(2 * kLarge, 7);

  // The writer's own cost, no reader yet.
  const std::size_t writer_alone = large_allocations_in([&] { writer->write(sample); });

  std::atomic<int> notices{0};
  std::atomic<bool> notice_on_writer_thread{false};
  const auto writer_thread = std::this_thread::get_id();
  auto pull = transport->create_pull_reader(topic, "vg::PointCloud", q, 4, [&](TransportReader&) {
    notice_on_writer_thread = std::this_thread::get_id() == writer_thread;
    notices++;
    return false;
  });
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1 && pull->matched_writers() == 1; }));

  const std::size_t with_pull = large_allocations_in([&] { writer->write(sample); });
  ASSERT_TRUE(wait_until([&] { return notices.load() == 1; }));
  EXPECT_EQ(with_pull, writer_alone) << "the pull reader copied the sample on the writer's thread";
  // A reader of this process gets its notice inside write(): the copy it does
  // not do there would have been the writer's.
  EXPECT_TRUE(notice_on_writer_thread.load());

  std::optional<RawSample> taken;
  std::size_t on_consumer = 0;
  std::thread consumer([&] { on_consumer = large_allocations_in([&] { taken = pull->take_next(); }); });
  consumer.join();
  ASSERT_TRUE(taken.has_value());
  EXPECT_EQ(taken->cdr, sample);
  EXPECT_EQ(taken->topic, topic);
  if (GetParam() == "fastdds") {
    EXPECT_EQ(on_consumer, 1u) << "the copy is the taking thread's";
  } else {
    // Cyclone: the reader's reference was the sample's last one, so its
    // buffer is moved out, no copy at all; with other references, one copy here.
    EXPECT_LE(on_consumer, 1u);
  }
  EXPECT_FALSE(pull->take_next().has_value());

  // The contrast: a create_reader() reader copies in the callback, on the
  // writer's thread (so the measure above sees a reader's copy).
  std::atomic<int> pushed{0};
  auto push = transport->create_reader(topic, "vg::PointCloud", q, [&](RawSample&&) { pushed++; });
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 2; }));
  const std::size_t with_push = large_allocations_in([&] { writer->write(sample); });
  ASSERT_TRUE(wait_until([&] { return pushed.load() == 1 && notices.load() == 2; }));
  EXPECT_EQ(with_push, writer_alone + 1);
}

TEST_P(PullReader, ADroppedNoticeDropsTheOldestWaitingSampleSoTheConsumerGetsWhatItsQueueKept) {
  auto transport = make_transport(loopback(GetParam()));
  const std::string topic = "/pull/queue_" + GetParam();
  QosSpec q;
  q.depth = 3;
  auto writer = transport->create_writer(topic, "vg::PointCloud", q);
  // The consumer's queue: latest 2, as the runtime's lane (drops the oldest, counts it).
  constexpr std::size_t kQueue = 2;
  std::mutex m;
  std::size_t pending = 0, dropped = 0;
  auto pull = transport->create_pull_reader(topic, "vg::PointCloud", q, kQueue, [&](TransportReader&) {
    std::lock_guard<std::mutex> lock(m);
    if (pending == kQueue) {
      dropped++;
      return true;
    }
    pending++;
    return false;
  });
  ASSERT_TRUE(wait_until([&] { return writer->matched_readers() == 1; }));
  for (std::uint8_t i = 0; i < 10; ++i) writer->write(tagged_cdr_sample(64, i));
  ASSERT_TRUE(wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return pending + dropped == 10;
  }));
  EXPECT_EQ(dropped, 8u);
  // What the queue kept, oldest first, and nothing more waits.
  for (std::uint8_t expected : {std::uint8_t{8}, std::uint8_t{9}}) {
    const auto s = pull->take_next();
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->cdr[4], expected);
  }
  EXPECT_FALSE(pull->take_next().has_value());
}

INSTANTIATE_TEST_SUITE_P(Middleware, PullReader, ::testing::Values("fastdds", "cyclonedds"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
