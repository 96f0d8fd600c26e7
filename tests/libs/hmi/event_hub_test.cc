// The page's event fan-out: per-client bounded queues, the latest event of
// each name handed to a new client.
#include <gtest/gtest.h>

#include <vacgrasp/hmi/event_hub.hpp>
#include <vacgrasp/hmi/web_server.hpp>

#include <thread>

using namespace vacgrasp::hmi;
using std::chrono::milliseconds;

TEST(EventHub, ANewClientGetsTheLatestEventOfEachName) {
  EventHub hub(10);
  hub.publish("a", "1");
  hub.publish("a", "2");
  hub.publish("b", "3");
  hub.publish("tick", "4", false);
  auto s = hub.subscribe(4);
  std::string r;
  ASSERT_TRUE(s->next(r, milliseconds(0)));
  EXPECT_EQ(r, "event: a\ndata: 2\n\n");
  ASSERT_TRUE(s->next(r, milliseconds(0)));
  EXPECT_EQ(r, "event: b\ndata: 3\n\n");
  EXPECT_FALSE(s->next(r, milliseconds(0)));
}

TEST(EventHub, ASlowClientLosesItsOldestEventsCountedAndOthersLoseNothing) {
  EventHub hub(3);
  auto slow = hub.subscribe(4);
  auto fast = hub.subscribe(4);
  std::string r;
  for (int i = 0; i < 5; ++i) {
    hub.publish("n", std::to_string(i));
    ASSERT_TRUE(fast->next(r, milliseconds(0)));
    EXPECT_EQ(r, "event: n\ndata: " + std::to_string(i) + "\n\n");
  }
  EXPECT_EQ(slow->dropped(), 2u);
  EXPECT_EQ(fast->dropped(), 0u);
  EXPECT_EQ(hub.dropped(), 2u);
  ASSERT_TRUE(slow->next(r, milliseconds(0)));
  EXPECT_EQ(r, "event: n\ndata: 2\n\n");
}

TEST(EventHub, ClientsBeyondTheLimitAreRefusedAndCloseWakesWaiters) {
  EventHub hub(3);
  auto a = hub.subscribe(1);
  EXPECT_EQ(hub.subscribe(1), nullptr);
  std::thread closer([&] {
    std::this_thread::sleep_for(milliseconds(50));
    hub.close();
  });
  std::string r;
  EXPECT_FALSE(a->next(r, milliseconds(10000)));  // returns at close, not at the timeout
  closer.join();
  EXPECT_TRUE(hub.closed());
  a.reset();
  EXPECT_EQ(hub.clients(), 0u);
}

TEST(WebAssets, ThePageLoadsNothingFromElsewhere) {
  for (const char* path : {"/index.html", "/hmi.js", "/hmi.css"}) {
    const Asset* a = find_asset(path);
    ASSERT_NE(a, nullptr) << path;
    const std::string text = a->text;
    EXPECT_EQ(text.find("http://"), std::string::npos) << path;
    EXPECT_EQ(text.find("https://"), std::string::npos) << path;
    EXPECT_EQ(text.find("//cdn"), std::string::npos) << path;
  }
  EXPECT_NE(std::string(find_asset("/index.html")->text).find("src=\"/hmi.js\""), std::string::npos);
  EXPECT_EQ(find_asset("/other.js"), nullptr);
}
