// Issue 13's speed figure: the `perception` component's own time per frame (the
// perception_ms it publishes: cloud received to estimate published, to_message
// included), p50 and p90, on
//  - the real mOSD scans (../shared/data/real/mosd, 640x480 Kinect-class; two of
//    them unorganized), per category and for the clutter scenes (mixed + complex);
//  - the synthetic 20-object scene config/scenes/e2e_20_objects.yaml at 640x480,
//    and the same scene seen by a 1280x720 camera (same vertical field of view:
//    fx = fy = 787.5 px), since mOSD has no 1280x720 frame;
// for our perception (segmenter.method organized) and the classic PCL chain
// (pcl_classic) in the same run, through the component on the test harness
// (runtime/testing: no DDS, the callback on this thread). Run it pinned to one
// core (taskset -c 0) and under the bench lock. Also printed: the thread CPU
// time of perceive() called directly on the same frame (library CPU, nearly
// independent of the machine's load) and its per-stage times (StageTiming).
// Component CPU = the thread CPU time of delivering the serialised cloud to the
// plugin (the runtime's decode of the sample, the callback: perceive(),
// to_message, publishing the estimate); the serialisation of the cloud is the
// camera's cost and has its own column (before session 8 it was inside
// component CPU: at 1280x720 most of the component-vs-library gap).
//
// --threads N: the component's `threads` parameter, and a WorkerPool of N for
// the direct perceive() calls (default 1). With N > 1 the CPU columns are the
// process's CPU time (every thread of the pool), not the calling thread's.
//
// --dump FILE writes every estimate of every frame (both methods, exact values
// as hex floats; the same stages as perceive(), mixed-pixel filter included) instead of timing: two builds' dumps are identical when a
// change keeps the clusters and estimates bit for bit.
//
//   perception_component_bench [--reps 5] [--classic-reps 1] [--only SUBSTR]
//                              [--no-classic] [--mosd DIR] [--dump FILE] [--threads N]
#include <algorithm>
#include <cmath>
#include <cstring>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/testing/harness.hpp>

#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/worker_pool.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "scene_dump.hpp"  // tests/libs/perception: the exact text of an estimate set
#include "synthetic_cloud.hpp"  // tests/libs/perception

namespace vp = vacgrasp::perception;
namespace vs = vacgrasp::synthetic;

namespace {

struct Frame {
  std::string name;
  std::vector<std::string> groups;  // the tables it counts in
  vp::Cloud cloud;
};

std::string mosd_category(const std::string& scene) {
  std::smatch m;
  static const std::regex re("(learn|test)([0-9]+)");
  if (!std::regex_match(scene, m, re)) return "other";
  const int n = std::stoi(m[2]);
  const int bounds_learn[] = {16, 24, 32, 44}, bounds_test[] = {15, 23, 30, 42, 54};
  const char* names[] = {"boxes", "stacked", "occluded", "cylinders", "mixed", "complex"};
  const int* b = m[1] == "learn" ? bounds_learn : bounds_test;
  const int nb = m[1] == "learn" ? 4 : 5;
  for (int i = 0; i < nb; ++i)
    if (n <= b[i]) return names[i];
  return names[nb];
}

vg::PointCloud to_msg(const vp::Cloud& c) {
  vg::PointCloud m;
  m.width(c.width);
  m.height(c.height);
  m.xyz(c.xyz);
  m.intrinsics().fx(c.intrinsics.fx);
  m.intrinsics().fy(c.intrinsics.fy);
  m.intrinsics().cx(c.intrinsics.cx);
  m.intrinsics().cy(c.intrinsics.cy);
  return m;
}

double pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  // Nearest rank: the smallest value with at least p of the samples at or below it.
  const std::size_t rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank > 0 ? rank - 1 : 0)];
}

double cpu_ms(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Times {
  std::vector<double> component_ms, component_cpu_ms, camera_cpu_ms, cpu_ms, seg_ms, est_ms, cluster_ms;
  std::size_t frames = 0, objects = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int reps = 5, classic_reps = 1, threads = 1;
  bool classic = true;
  std::string only, dump, source_dir = VACGRASP_SOURCE_DIR;
  std::string mosd_dir = source_dir + "/../shared/data/real/mosd";
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&]() -> std::string {
      if (a + 1 >= argc) {
        std::fprintf(stderr, "%s: expected a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++a];
    };
    if (arg == "--reps") reps = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--classic-reps") classic_reps = std::max(1, std::atoi(value().c_str()));
    else if (arg == "--no-classic") classic = false;
    else if (arg == "--only") only = value();
    else if (arg == "--mosd") mosd_dir = value();
    else if (arg == "--dump") dump = value();
    else if (arg == "--threads") threads = std::max(1, std::atoi(value().c_str()));
    else {
      std::fprintf(stderr, "unknown argument '%s' (see the header of %s)\n", arg.c_str(), __FILE__);
      return 2;
    }
  }

  // ---- Frames.
  std::vector<Frame> frames;
  if (std::filesystem::is_directory(mosd_dir)) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(mosd_dir))
      if (e.path().extension() == ".pcd") names.push_back(e.path().stem().string());
    std::sort(names.begin(), names.end());
    for (const std::string& n : names) {
      if (!only.empty() && n.find(only) == std::string::npos) continue;
      Frame f;
      f.name = "mosd/" + n;
      f.cloud = vp::read_cloud_file(mosd_dir + "/" + n + ".pcd", {}, 0.001);
      const std::string cat = mosd_category(n);
      f.groups = {"mOSD all 640x480", "mOSD " + cat};
      if (cat == "mixed" || cat == "complex") f.groups.push_back("mOSD clutter (mixed + complex)");
      frames.push_back(std::move(f));
    }
  } else {
    std::fprintf(stderr, "mOSD data not found at %s: real scenes skipped\n", mosd_dir.c_str());
  }
  {
    vs::Scene scene = vs::load_scene(source_dir + "/config/scenes/e2e_20_objects.yaml");
    const vs::Intrinsics vga = scene.intrinsics;
    vs::Intrinsics hd{1280, 720, 787.5, 787.5, 639.5, 359.5};
    for (const auto& [intr, label] : {std::pair{vga, std::string("640x480")}, std::pair{hd, std::string("1280x720")}}) {
      scene.intrinsics = intr;
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        Frame f;
        f.name = "e2e_20_objects " + label + " seed " + std::to_string(seed);
        if (!only.empty() && f.name.find(only) == std::string::npos) continue;
        f.cloud = vg_test::cloud_of(vs::render(scene, seed));
        f.groups = {"synthetic 20 objects " + label};
        frames.push_back(std::move(f));
      }
    }
  }
  if (frames.empty()) {
    std::fprintf(stderr, "no frame matches --only '%s'\n", only.c_str());
    return 2;
  }

  vp::WorkerPool pool(threads);
  // One thread: the calling thread's CPU time; more: the process's (the pool's threads too).
  const clockid_t cpu_clock = threads > 1 ? CLOCK_PROCESS_CPUTIME_ID : CLOCK_THREAD_CPUTIME_ID;

  // ---- --dump: exact estimates, no timing.
  if (!dump.empty()) {
    std::FILE* f = std::fopen(dump.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "%s: cannot write\n", dump.c_str());
      return 2;
    }
    // One workspace over every frame, as the component keeps it (its results are
    // those without one: a dump of a build before it matches).
    vp::PerceptionWorkspace workspace;
    for (const Frame& fr : frames)
      for (const char* method : {"organized", "pcl_classic"}) {
        if (!classic && std::string(method) == "pcl_classic") continue;
        vp::PerceptionConfig cfg;
        cfg.segmenter.method = method;
        // As perceive() does: the mixed-pixel filter first (ours only), then segment and estimate.
        vp::Cloud filtered = fr.cloud;
        if (cfg.segmenter.method != "pcl_classic" && fr.cloud.view().size() <= cfg.segmenter.max_input_points &&
            cfg.mixed_pixels.enabled)
          for (std::uint32_t i : vp::find_mixed_pixels(fr.cloud.view(), cfg.mixed_pixels))
            for (int a = 0; a < 3; ++a) filtered.xyz[3 * i + a] = std::numeric_limits<float>::quiet_NaN();
        const vp::CloudView view = filtered.view();
        const vp::Segmentation seg = vp::segment(view, cfg.segmenter, nullptr, &pool);
        vp::SceneEstimate s;
        s.objects = vp::estimate_objects(seg, view, cfg.estimator, &pool, &workspace);
        s.table_found = seg.table_found;
        s.table = seg.table;
        s.status = seg.status;
        std::fputs(vg_test::dump_scene(fr.name + " " + method, seg, s).c_str(), f);
      }
    std::fclose(f);
    std::fprintf(stderr, "wrote %s (%zu frames)\n", dump.c_str(), frames.size());
    return 0;
  }

  // ---- Timing through the component.
  struct Run {
    std::string label, params;
    int reps;
  };
  std::vector<Run> runs;
  const std::string threads_param = "threads: " + std::to_string(threads) + "\n";
  runs.push_back({"ours", threads_param, reps});
  if (classic) runs.push_back({"classic PCL", threads_param + "segmenter: {method: pcl_classic}\nobject_estimator: {footprint_method: pca, cylinder_refinement: false}\n", classic_reps});

  std::vector<std::string> group_order;
  for (const Frame& f : frames)
    for (const std::string& g : f.groups)
      if (std::find(group_order.begin(), group_order.end(), g) == group_order.end()) group_order.push_back(g);

  std::map<std::string, std::map<std::string, Times>> times;  // run -> group -> times
  for (const Run& run : runs) {
    vacgrasp::testing::HarnessOptions opts;
    vacgrasp::testing::ComponentHarness h("perception", run.params, opts);
    h.start();
    vp::PerceptionConfig cfg;
    if (run.label == "classic PCL") {
      cfg.segmenter.method = "pcl_classic";
      cfg.estimator.footprint_method = "pca";
      cfg.estimator.cylinder_refinement = false;
    }
    for (const Frame& fr : frames) {
      const vg::PointCloud msg = to_msg(fr.cloud);
      std::vector<double> comp, comp_cpu, cam_cpu, cpu, seg, est, clu;
      std::size_t objects = 0;
      for (int r = 0; r < run.reps + 1; ++r) {
        h.clear_outputs();
        // The camera's side apart: serialising the cloud (what push() does first)
        // is the sender's cost, not the perception process's; timed on its own.
        const double scpu0 = cpu_ms(cpu_clock);
        std::vector<std::uint8_t> cdr;
        vacgrasp::serialize_message(msg, cdr);
        const double ccpu0 = cpu_ms(cpu_clock);
        h.push_cdr("cloud", vacgrasp::MessageTraits<vg::PointCloud>::type_name(), std::move(cdr));
        const double ccpu1 = cpu_ms(cpu_clock);
        const auto out = h.outputs<vg::ObjectEstimate>("objects");
        if (out.size() != 1) {
          std::fprintf(stderr, "%s: %zu outputs for one cloud\n", fr.name.c_str(), out.size());
          return 1;
        }
        objects = out[0].objects().size();
        // Stage split from the library on the same frame (not through the component).
        const double cpu0 = cpu_ms(cpu_clock);
        const vp::SceneEstimate s = vp::perceive(fr.cloud.view(), cfg, &pool);
        const double cpu1 = cpu_ms(cpu_clock);
        if (r == 0) continue;  // warm-up
        cpu.push_back(cpu1 - cpu0);
        comp.push_back(out[0].perception_ms());
        comp_cpu.push_back(ccpu1 - ccpu0);
        cam_cpu.push_back(ccpu0 - scpu0);
        seg.push_back(s.timing.crop_ms + s.timing.downsample_ms + s.timing.table_ms + s.timing.cluster_ms);
        clu.push_back(s.timing.cluster_ms);
        est.push_back(s.timing.estimate_ms);
      }
      std::fprintf(stderr, "%-22s %-36s objects %2zu  perception_ms p50 %7.2f p90 %7.2f\n", run.label.c_str(),
                   fr.name.c_str(), objects, pct(comp, 0.5), pct(comp, 0.9));
      for (const std::string& g : fr.groups) {
        Times& t = times[run.label][g];
        t.component_ms.insert(t.component_ms.end(), comp.begin(), comp.end());
        t.component_cpu_ms.insert(t.component_cpu_ms.end(), comp_cpu.begin(), comp_cpu.end());
        t.camera_cpu_ms.insert(t.camera_cpu_ms.end(), cam_cpu.begin(), cam_cpu.end());
        t.cpu_ms.insert(t.cpu_ms.end(), cpu.begin(), cpu.end());
        t.seg_ms.insert(t.seg_ms.end(), seg.begin(), seg.end());
        t.cluster_ms.insert(t.cluster_ms.end(), clu.begin(), clu.end());
        t.est_ms.insert(t.est_ms.end(), est.begin(), est.end());
        ++t.frames;
        t.objects += objects;
      }
    }
  }

  std::printf("threads %d\n", threads);
  std::printf("| frames | run | n frames | objects per frame | component p50 ms | component p90 ms | component CPU p50 ms | "
              "component CPU p90 ms | serialise (camera side) CPU p50 ms | library CPU p50 ms | "
              "library CPU p90 ms | segmentation p50 ms | of it clusters p50 ms | estimation p50 ms |\n"
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& g : group_order)
    for (const Run& run : runs) {
      const Times& t = times[run.label][g];
      if (t.frames == 0) continue;
      std::printf("| %s | %s | %zu | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n", g.c_str(),
                  run.label.c_str(), t.frames, static_cast<double>(t.objects) / static_cast<double>(t.frames),
                  pct(t.component_ms, 0.5), pct(t.component_ms, 0.9), pct(t.component_cpu_ms, 0.5),
                  pct(t.component_cpu_ms, 0.9), pct(t.camera_cpu_ms, 0.5), pct(t.cpu_ms, 0.5), pct(t.cpu_ms, 0.9),
                  pct(t.seg_ms, 0.5), pct(t.cluster_ms, 0.5), pct(t.est_ms, 0.5));
    }
  return 0;
}
