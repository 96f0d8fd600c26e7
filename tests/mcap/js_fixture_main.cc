// Writes the files the reference-reader check reads: the same recording with
// no compression, zstd and lz4, plus expected.json with the per-topic counts.
#include <fstream>
#include <iostream>

#include <vacgrasp/mcap/writer.hpp>

#include "test_support.hpp"

#ifdef VACGRASP_HAVE_MSGS
#include <vacgrasp/messages.hpp>
#endif

int main(int argc, char** argv) {
  using namespace vacgrasp::mcap;
  if (argc != 2) {
    std::cerr << "usage: vacgrasp_mcap_js_fixture OUT_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const int clouds = 30, statuses = 90;
  try {
    for (Compression c : {Compression::None, Compression::Zstd, Compression::Lz4}) {
      WriterOptions options;
      options.compression = c;
      options.chunk_size_bytes = 16 * 1024;
      Writer writer(dir + "/fixture_" + (c == Compression::None ? std::string("none") : compression_name(c)) + ".mcap", options);
      const auto s1 = writer.add_schema("vg::PointCloud", "omgidl", vgtest::schema_text("PointCloud.idl"));
      const auto s2 = writer.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
      const auto c1 = writer.add_channel(s1, "/camera/cloud", "cdr", {{"qos.reliability", "reliable"}, {"qos.durability", "volatile"}});
      const auto c2 = writer.add_channel(s2, "/gripper/status", "cdr", {{"qos.reliability", "best_effort"}});
      writer.write_attachment({0, 0, "graph.yaml", "application/yaml", "nodes: []\n"});
      writer.write_metadata({"vacgrasp", {{"cell", "test"}}});
#ifdef VACGRASP_HAVE_MSGS
      // Every topic type, serialised by the generated codec, with the schema
      // text the recorder stores (vacgrasp::message_schema_idl).
      const auto s3 = writer.add_schema("vg::GraspCommand", "omgidl", vacgrasp::message_schema_idl("vg::GraspCommand"));
      const auto s4 = writer.add_schema("vg::ObjectEstimate", "omgidl", vacgrasp::message_schema_idl("vg::ObjectEstimate"));
      const auto c3 = writer.add_channel(s3, "/grasp/command", "cdr");
      const auto c4 = writer.add_channel(s4, "/perception/objects", "cdr");
      for (std::uint32_t k = 0; k < 5; ++k) {
        vg::GraspCommand command;
        command.header().seq(k);
        command.header().frame_id("rcs");
        vg::Grasp g;
        g.object_id(k);
        g.cup_centers_rcs()[1].y(-0.0125);
        g.vacuum_level().name("medium");
        command.grasps().push_back(g);
        command.pick_order("highest_first");
        std::vector<std::uint8_t> bytes;
        vacgrasp::serialize_message(command, bytes);
        writer.write_message(c3, k, 1'700'000'000'000'000'000ull + k, 0, bytes.data(), bytes.size());
        vg::ObjectEstimate estimate;
        estimate.header().seq(k);
        estimate.header().frame_id("ccs");
        vg::EstimatedObject o;
        o.id(k);
        o.mass_source(vg::MASS_GIVEN);
        o.top_surface_points_scs({0.5f, 0.25f, 0.0f});
        estimate.objects().push_back(o);
        vacgrasp::serialize_message(estimate, bytes);
        writer.write_message(c4, k, 1'700'000'000'000'000'000ull + k, 0, bytes.data(), bytes.size());
      }
#endif
      std::uint32_t cloud_seq = 0, status_seq = 0;
      for (int i = 0; i < clouds + statuses; ++i) {
        const std::uint64_t t = 1'700'000'000'000'000'000ull + static_cast<std::uint64_t>(i) * 11'000'000ull;
        if (i % 4 == 0) {
          // every 5th cloud is larger than a chunk: it gets a chunk of its own
          const auto d = vgtest::point_cloud_cdr(cloud_seq, cloud_seq % 5 == 0 ? 2000 : 200);
          writer.write_message(c1, cloud_seq++, t, t, d.data(), d.size());
        } else {
          const auto d = vgtest::vacuum_status_cdr(status_seq, status_seq % 5, -0.5, status_seq % 7 == 3 ? 9 : 0);
          writer.write_message(c2, status_seq++, t, t, d.data(), d.size());
        }
      }
      writer.close();
    }
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  std::ofstream expected(dir + "/expected.json");
  expected << "{\"counts\": {";
#ifdef VACGRASP_HAVE_MSGS
  expected << "\"/grasp/command\": 5, \"/perception/objects\": 5, ";
#endif
  expected << "\"/camera/cloud\": " << clouds << ", \"/gripper/status\": " << statuses << "}}\n";
  return 0;
}
