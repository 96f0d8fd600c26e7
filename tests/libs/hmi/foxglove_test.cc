// The Foxglove WebSocket protocol pieces and the derived well-known messages.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <vacgrasp/hmi/foxglove_derived.hpp>
#include <vacgrasp/hmi/foxglove_protocol.hpp>
#include <vacgrasp/hmi/geometry.hpp>

#include "test_scene.hpp"

using namespace vacgrasp::foxglove;
using nlohmann::json;

TEST(FoxgloveProtocol, MessageDataFrameIsOpcodeSubscriptionTimestampPayloadLittleEndian) {
  const std::uint8_t payload[] = {0xaa, 0xbb};
  const std::string f = message_data_frame(0x01020304, 0x1122334455667788ull, payload, 2);
  ASSERT_EQ(f.size(), 15u);
  EXPECT_EQ(f[0], 0x01);
  EXPECT_EQ(static_cast<std::uint8_t>(f[1]), 0x04);
  EXPECT_EQ(static_cast<std::uint8_t>(f[4]), 0x01);
  EXPECT_EQ(static_cast<std::uint8_t>(f[5]), 0x88);
  EXPECT_EQ(static_cast<std::uint8_t>(f[12]), 0x11);
  EXPECT_EQ(static_cast<std::uint8_t>(f[13]), 0xaa);
}

TEST(FoxgloveProtocol, AdvertiseCarriesSchemaAndEncodings) {
  const json a = json::parse(advertise_json({{3, "/t", "cdr", "vg::Clock", "module vg {};", "omgidl"}}));
  EXPECT_EQ(a["op"], "advertise");
  EXPECT_EQ(a["channels"][0]["id"], 3);
  EXPECT_EQ(a["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(a["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(json::parse(server_info_json("n", "s"))["op"], "serverInfo");
}

TEST(FoxgloveProtocol, ClientOpsAreParsedAndBadOnesSayWhatIsWrong) {
  const ClientOp s = parse_client_op(R"({"op":"subscribe","subscriptions":[{"id":5,"channelId":2}]})");
  ASSERT_EQ(s.subscribe.size(), 1u);
  EXPECT_EQ(s.subscribe[0], (std::pair<std::uint32_t, std::uint32_t>{5, 2}));
  EXPECT_EQ(parse_client_op(R"({"op":"unsubscribe","subscriptionIds":[5,6]})").unsubscribe.size(), 2u);
  EXPECT_EQ(parse_client_op(R"({"op":"advertise","channels":[]})").op, "advertise");
  auto error_of = [](const std::string& text) {
    try {
      parse_client_op(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of("not json"), "not a JSON object");
  EXPECT_EQ(error_of(R"({"x":1})"), "no 'op' string");
  EXPECT_EQ(error_of(R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":2}]})"),
            "subscribe: 'id' must be a non-negative integer");
}

TEST(SendQueue, DropsTheOldestBeyondItsCountOrBytesAndCountsThem) {
  SendQueue q(3, 1000);
  for (int i = 0; i < 5; ++i) q.push(std::string(10, static_cast<char>('a' + i)));
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  std::string m;
  ASSERT_TRUE(q.pop(m));
  EXPECT_EQ(m[0], 'c');
  SendQueue bytes(100, 25);
  for (int i = 0; i < 4; ++i) bytes.push(std::string(10, 'x'));
  EXPECT_EQ(bytes.size(), 2u);
  EXPECT_EQ(bytes.bytes(), 20u);
  bytes.push(std::string(100, 'y'));  // one message over the bound alone is kept
  EXPECT_EQ(bytes.size(), 1u);
  EXPECT_EQ(bytes.dropped(), 4u);
}

TEST(FoxgloveProtocol, Base64MatchesTheRfcVectors) {
  auto b = [](const std::string& s) { return base64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()); };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

TEST(FoxgloveDerived, PointCloudLeavesOutInvalidPointsAndThinsByStride) {
  const json all = json::parse(point_cloud_json(hmi_test::cloud(1), 1));
  EXPECT_EQ(all["point_stride"], 12);
  EXPECT_EQ(all["fields"].size(), 3u);
  // 8 points, one NaN: 7 * 12 bytes = 84 -> 112 base64 characters.
  EXPECT_EQ(all["data"].get<std::string>().size(), 112u);
  const json thin = json::parse(point_cloud_json(hmi_test::cloud(1), 2));
  EXPECT_EQ(thin["data"].get<std::string>().size(), 4u * ((1 * 12 + 2) / 3));  // columns 0, 2 of row 0; 0 is NaN
  vg::PointCloud coloured = hmi_test::cloud(1);
  coloured.rgb(std::vector<std::uint8_t>(24, 7));
  const json c = json::parse(point_cloud_json(coloured, 1));
  EXPECT_EQ(c["point_stride"], 16);
  EXPECT_EQ(c["fields"].size(), 7u);
}

TEST(FoxgloveDerived, SceneHasABoxPerObjectAndTwoCupCylindersPerFeasibleGrasp) {
  const auto objects = hmi_test::estimate(1, vg::QUALITY_FEW_POINTS);
  const auto grasps = hmi_test::command(1);
  const json s = json::parse(scene_update_json(objects, &grasps, 0.008));
  ASSERT_EQ(s["entities"].size(), 2u);
  EXPECT_EQ(s["deletions"][0]["type"], 1);
  const auto& box = s["entities"][0];
  EXPECT_EQ(box["frame_id"], "ccs");
  EXPECT_EQ(box["cubes"][0]["size"]["x"], 0.1);
  EXPECT_NE(box["texts"][0]["text"].get<std::string>().find("unsure"), std::string::npos);
  const auto& cups = s["entities"][1];
  EXPECT_EQ(cups["frame_id"], "rcs");
  ASSERT_EQ(cups["cylinders"].size(), 2u);
  EXPECT_EQ(cups["cylinders"][0]["pose"]["position"]["x"], 1.08);
  EXPECT_EQ(cups["cylinders"][0]["size"]["x"], 0.016);
  const auto infeasible = hmi_test::command(1, false);
  EXPECT_EQ(json::parse(scene_update_json(objects, &infeasible, 0.008))["entities"].size(), 1u);
}

TEST(FoxgloveDerived, FrameTransformPutsTheObjectWhereItsRobotPoseSays) {
  auto objects = hmi_test::estimate(1);
  // A rotated camera: 90 degrees about z, so the transform is not a translation.
  const double h = std::sqrt(0.5);
  objects.objects()[0].ocs_in_ccs(hmi_test::pose(0.1, 0.2, 1.0, 0, 0, h, h));
  objects.objects()[0].ocs_in_rcs(hmi_test::pose(0.5, -0.3, 0.2));
  const json t = json::parse(frame_transforms_json(objects))["transforms"][0];
  EXPECT_EQ(t["parent_frame_id"], "rcs");
  EXPECT_EQ(t["child_frame_id"], "ccs");
  using namespace vacgrasp::hmi;
  const Transform rcs_ccs{{t["rotation"]["x"], t["rotation"]["y"], t["rotation"]["z"], t["rotation"]["w"]},
                          {t["translation"]["x"], t["translation"]["y"], t["translation"]["z"]}};
  const Vec3 p = apply(rcs_ccs, {0.1, 0.2, 1.0});
  EXPECT_NEAR(p.x, 0.5, 1e-12);
  EXPECT_NEAR(p.y, -0.3, 1e-12);
  EXPECT_NEAR(p.z, 0.2, 1e-12);
  EXPECT_TRUE(frame_transforms_json(vg::ObjectEstimate{}).empty());
}

TEST(FoxgloveDerived, SchemasAreTheWellKnownOnes) {
  EXPECT_EQ(json::parse(point_cloud_schema())["title"], "foxglove.PointCloud");
  EXPECT_EQ(json::parse(scene_update_schema())["title"], "foxglove.SceneUpdate");
  EXPECT_EQ(json::parse(frame_transforms_schema())["title"], "foxglove.FrameTransforms");
}
