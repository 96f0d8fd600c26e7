// The hmi_web component on the harness: its configuration errors, and the
// page it serves over real HTTP (ports 18083-18087, one per test: ctest runs them in parallel) for the messages pushed in.
// In a real browser against a running cell: tests/integration/hmi/.
#include <gtest/gtest.h>

#include <httplib.h>

#include <vacgrasp/testing/harness.hpp>

#include <sys/socket.h>
#include <netinet/in.h>
#include <unistd.h>

using vacgrasp::ConfigError;
using vacgrasp::testing::ComponentHarness;
using vacgrasp::testing::HarnessOptions;

namespace {

HarnessOptions options(bool bind_trigger) {
  HarnessOptions o;
  o.id = "hmi";
  o.source = "g.yaml";
  if (!bind_trigger) o.outputs["trigger"] = {};
  return o;
}

std::string construct_error(const std::string& params, bool bind_trigger) {
  try {
    ComponentHarness h("hmi_web", params, options(bind_trigger));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}
}  // namespace

TEST(HmiWeb, ControlsWithoutABoundTriggerOutputAreAConfigError) {
  const std::string e = construct_error("port: 18083\ncontrols: true\n", false);
  EXPECT_NE(e.find("controls"), std::string::npos) << e;
  EXPECT_NE(e.find("outputs: {trigger: /cell/trigger}"), std::string::npos) << e;
}

TEST(HmiWeb, APortInUseIsALocatedErrorNamingTheAddress) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(18084);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  const std::string e = construct_error("port: 18084\n", true);
  ::close(fd);
  EXPECT_NE(e.find("g.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("port"), std::string::npos) << e;
  EXPECT_NE(e.find("127.0.0.1:18084"), std::string::npos) << e;
}

TEST(HmiWeb, ServesThePageAndRefusesEveryPostWithoutControls) {
  ComponentHarness h("hmi_web", "port: 18085\n", options(true));
  h.start();
  httplib::Client c("127.0.0.1", 18085);
  auto page = c.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("/hmi.js"), std::string::npos);
  EXPECT_EQ(c.Get("/frame.bmp")->status, 404);  // no frame yet
  for (const char* path : {"/api/trigger", "/api/reset", "/api/x", "/"}) {
    auto r = c.Post(path, "", "text/plain");
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
  }
  h.advance(0.2);
  EXPECT_TRUE(h.outputs<vg::CellTrigger>("trigger").empty());
}

TEST(HmiWeb, AControlPostIsPublishedAsACellTriggerOnTheComponentsThread) {
  ComponentHarness h("hmi_web", "port: 18086\ncontrols: true\n", options(true));
  h.start();
  httplib::Client c("127.0.0.1", 18086);
  EXPECT_EQ(c.Post("/api/trigger", "", "text/plain")->status, 202);
  EXPECT_EQ(c.Post("/api/reset", "", "text/plain")->status, 202);
  EXPECT_EQ(c.Post("/api/explode", "", "text/plain")->status, 404);
  h.advance(0.1);
  const auto out = h.outputs<vg::CellTrigger>("trigger");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].command(), vg::CELL_CMD_TRIGGER);
  EXPECT_EQ(out[1].command(), vg::CELL_CMD_RESET);
  EXPECT_NE(out[0].request_id(), out[1].request_id());
}

TEST(HmiWeb, TheLatestFrameIsServedAsABitmapOfTheCloud) {
  ComponentHarness h("hmi_web", "port: 18087\n", options(true));
  h.start();
  vg::PointCloud cloud;
  cloud.width(4);
  cloud.height(3);
  cloud.xyz(std::vector<float>(36, 1.0f));
  cloud.rgb(std::vector<std::uint8_t>(36, 200));
  h.push("cloud", cloud);
  httplib::Client c("127.0.0.1", 18087);
  auto r = c.Get("/frame.bmp");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/bmp");
  EXPECT_EQ(r->body.size(), 54u + 3u * 12u);  // 4 x 3 pixels, 12-byte rows
}
