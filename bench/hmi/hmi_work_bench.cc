// bench/hmi: the per-frame work of hmi_web and foxglove_bridge on a demo
// frame, timed alone (CPU-bound, one thread), so their CPU at 30 Hz follows
// from ms per frame even on a machine too loaded for the end-to-end run
// (hmi_bench.mjs) to tell 1 ms apart. Usage: vacgrasp_hmi_work_bench [REPEATS]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include <vacgrasp/cloud_io/cloud_io.hpp>
#include <vacgrasp/hmi/cell_view.hpp>
#include <vacgrasp/hmi/foxglove_derived.hpp>
#include <vacgrasp/hmi/foxglove_protocol.hpp>

namespace {
double ms_per_call(int repeats, const std::function<void()>& f) {
  f();  // warm caches and allocations
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  return vacgrasp::hmi::percentile(t, 0.5);
}
}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 30;
  vacgrasp::cloud_io::DepthImageOptions o;
  o.intrinsics = vacgrasp::cloud_io::load_intrinsics_file(VACGRASP_SOURCE_DIR "/config/data/demo/intrinsics.yaml");
  const auto frame = vacgrasp::cloud_io::load_cloud_file(VACGRASP_SOURCE_DIR "/config/data/demo/frame_001.png", o);
  vg::PointCloud cloud;
  cloud.width(frame.width);
  cloud.height(frame.height);
  cloud.xyz(frame.xyz);
  cloud.intrinsics().fx(o.intrinsics.fx);
  cloud.intrinsics().fy(o.intrinsics.fy);
  cloud.intrinsics().cx(o.intrinsics.cx);
  cloud.intrinsics().cy(o.intrinsics.cy);
  std::vector<std::uint8_t> cdr;
  vacgrasp::serialize_message(cloud, cdr);

  vacgrasp::hmi::FrameImage image;
  const double render = ms_per_call(repeats, [&] { image = vacgrasp::hmi::render_frame(cloud); });
  std::string bmp;
  const double encode = ms_per_call(repeats, [&] { bmp = vacgrasp::hmi::encode_bmp(image); });
  vg::PointCloud decoded;
  const double decode = ms_per_call(repeats, [&] { vacgrasp::deserialize_message(cdr, decoded); });
  std::string json;
  const double fg_cloud = ms_per_call(repeats, [&] { json = vacgrasp::foxglove::point_cloud_json(cloud, 2); });
  std::string f;
  const double fg_frame = ms_per_call(repeats, [&] { f = vacgrasp::foxglove::message_data_frame(1, 0, cdr.data(), cdr.size()); });

  std::printf("demo frame %ux%u, %zu bytes of CDR; median of %d\n", frame.width, frame.height, cdr.size(), repeats);
  std::printf("| work | ms per frame | %% of a core at the rate |\n|---|---|---|\n");
  auto row = [](const char* what, double ms, double hz) { std::printf("| %s | %.2f | %.1f at %.0f Hz |\n", what, ms, ms * hz / 10.0, hz); };
  row("hmi_web: decode the cloud (every frame)", decode, 30);
  row("hmi_web: depth rendering (image_rate_hz 10)", render, 10);
  row("hmi_web: BMP of the frame (image_rate_hz 10)", encode, 10);
  row("foxglove_bridge: raw CDR frame for one client", fg_frame, 30);
  row("foxglove_bridge: decode for the derived cloud (cloud_rate_hz 10)", decode, 10);
  row("foxglove_bridge: foxglove.PointCloud JSON, stride 2 (cloud_rate_hz 10)", fg_cloud, 10);
  std::printf("derived cloud: %zu bytes of JSON; BMP %zu bytes\n", json.size(), bmp.size());
  return 0;
}
