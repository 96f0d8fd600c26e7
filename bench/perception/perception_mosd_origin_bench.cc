// The real-data benchmark of issue 13 over every labelled mOSD scene in the
// folder (../shared/data/real/mosd, or argv[1]), per category:
//  - segment level: labelled objects found as their own cluster (IoU >= 0.5) and
//    false clusters (IoU < 0.5 against every object), the perception_mosd_bench metric;
//  - origin level: an estimate is right when its grasp origin (SCS origin) lands on
//    an object's true top within 3 cm horizontally (in the table plane) and 1.5 cm
//    in height. Recall = objects with a right estimate / objects; precision = right
//    estimates / estimates (one-to-one, nearest first).
// The truth comes from the labels only: the table plane is a least-squares fit to
// the table-labelled points (labels 1-9); an object's top height is the 98th
// percentile of its heights above that plane, its top region its points within
// 1 cm of that height, and its true origin the centroid of the top region, or,
// when the region touches the image border (the top is cut), the centre of the
// region's minimum-area rectangle in the table plane.
// Both segmentation methods run on the same frames: ours ("organized") and the
// paper's classic PCL chain ("pcl_classic"), with their default parameters (no
// tuning to these scenes). Prints markdown tables. Times: the least thread CPU
// time of --repeat N runs of perceive() per scene (default 1).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include "mosd_score.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/regrid.hpp"

namespace vp = vacgrasp::perception;

namespace {

constexpr double kHorizontalToleranceM = 0.03;
constexpr double kHeightToleranceM = 0.015;
constexpr double kTopBandM = 0.01;
constexpr double kTopPercentile = 0.98;
constexpr int kBorderPx = 2;

// OSD's own category boundaries (README of the data set).
std::string category_of(const std::string& scene) {
  std::smatch m;
  static const std::regex re("(learn|test)([0-9]+)");
  if (!std::regex_match(scene, m, re)) return "other";
  const int n = std::stoi(m[2]);
  if (m[1] == "learn") {
    if (n <= 16) return "boxes";
    if (n <= 24) return "stacked";
    if (n <= 32) return "occluded";
    return "cylinders";
  }
  if (n <= 15) return "boxes";
  if (n <= 23) return "stacked";
  if (n <= 30) return "occluded";
  if (n <= 42) return "cylinders";
  if (n <= 54) return "mixed";
  return "complex";
}

// Centre of the minimum-area rectangle of 2-D points (rotating over hull edges).
Eigen::Vector2d min_area_rect_center(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k > 1 ? k - 1 : k);
  if (hull.size() < 3) {
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& q : p) c += q;
    return c / static_cast<double>(std::max<std::size_t>(1, p.size()));
  }
  double best_area = INFINITY;
  Eigen::Vector2d best_center = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d e = (hull[(i + 1) % hull.size()] - hull[i]).normalized();
    const Eigen::Vector2d f(-e.y(), e.x());
    double a0 = INFINITY, a1 = -INFINITY, b0 = INFINITY, b1 = -INFINITY;
    for (const auto& q : hull) {
      a0 = std::min(a0, e.dot(q)), a1 = std::max(a1, e.dot(q));
      b0 = std::min(b0, f.dot(q)), b1 = std::max(b1, f.dot(q));
    }
    if ((a1 - a0) * (b1 - b0) < best_area) {
      best_area = (a1 - a0) * (b1 - b0);
      best_center = e * (a0 + a1) / 2 + f * (b0 + b1) / 2;
    }
  }
  return best_center;
}

struct TruthTop {
  Eigen::Vector2d origin_in_plane;
  double height_m;
  bool cut;
};

// Where each point of the scene's cloud sits in the camera's image, for the
// border test: the pixel itself for an organized cloud; for an unorganized one
// (test56, test58: one row of points) its pixel in the re-grid perceive() makes
// (regrid_unorganized, without padding), or -1 when it has none. Without this an
// unorganized cloud's every point is in "row 0" and every top counts as cut.
struct ImagePlace {
  std::vector<std::int32_t> col, row;  // per point; empty: organized (index % width, index / width)
  long width = 0, height = 0;
};

ImagePlace image_place(const vp::Cloud& cloud, const vp::SegmenterConfig& config) {
  ImagePlace place;
  if (cloud.height > 1) return place;
  vp::RegridOptions options;
  options.max_points = config.max_input_points;
  const vp::RegriddedCloud grid = vp::regrid_unorganized(cloud.view(), options);
  if (!grid.ok) return place;
  place.width = grid.cloud.width, place.height = grid.cloud.height;
  place.col.assign(cloud.xyz.size() / 3, -1), place.row.assign(cloud.xyz.size() / 3, -1);
  for (std::size_t px = 0; px < grid.source.size(); ++px)
    if (grid.source[px] != vp::RegriddedCloud::kHole && grid.source[px] < place.col.size()) {
      place.col[grid.source[px]] = static_cast<std::int32_t>(px % grid.cloud.width);
      place.row[grid.source[px]] = static_cast<std::int32_t>(px / grid.cloud.width);
    }
  return place;
}

std::vector<TruthTop> truth_tops(const vp::Cloud& cloud, const std::vector<int>& labels, const vg_test::LabelledTable& table,
                                 vg_test::Grouping grouping, int shift_x = 0, int shift_y = 0, const ImagePlace& place = {}) {
  std::map<int, std::vector<std::size_t>> objects;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 20 && cloud.view().point(i).allFinite()) objects[vg_test::truth_segment(labels[i], grouping)].push_back(i);
  std::vector<TruthTop> tops;
  for (const auto& [id, idx] : objects) {
    std::vector<double> h;
    for (std::size_t i : idx) h.push_back(table.height(cloud.view().point(i).cast<double>()));
    std::vector<double> sorted = h;
    std::sort(sorted.begin(), sorted.end());
    const double top = sorted[static_cast<std::size_t>(kTopPercentile * (sorted.size() - 1))];
    std::vector<Eigen::Vector2d> region;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    bool cut = false;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      if (h[k] < top - kTopBandM) continue;
      const Eigen::Vector2d q = table.in_plane(cloud.view().point(idx[k]).cast<double>());
      region.push_back(q);
      centroid += q;
      // The border of the camera's image (without the --phase-shift padding).
      if (!place.col.empty()) {
        const long col = place.col[idx[k]], row = place.row[idx[k]];
        if (col >= 0 && (col < kBorderPx || row < kBorderPx || col >= place.width - kBorderPx || row >= place.height - kBorderPx))
          cut = true;
        continue;
      }
      const long col = static_cast<long>(idx[k] % cloud.width) - shift_x, row = static_cast<long>(idx[k] / cloud.width) - shift_y;
      if (col < kBorderPx || row < kBorderPx || col >= long(cloud.width) - shift_x - kBorderPx ||
          row >= long(cloud.height) - shift_y - kBorderPx)
        cut = true;
    }
    centroid /= static_cast<double>(region.size());
    tops.push_back({cut ? min_area_rect_center(region) : centroid, top, cut});
  }
  return tops;
}

// Estimates whose SCS origin lands on a truth top (one-to-one, nearest pairs first).
int origins_right(const vp::SceneEstimate& scene, const std::vector<TruthTop>& tops, const vg_test::LabelledTable& table) {
  struct Pair { double dist; std::size_t est, obj; };
  std::vector<Pair> pairs;
  for (std::size_t e = 0; e < scene.objects.size(); ++e) {
    const Eigen::Vector3d o = scene.objects[e].scs_in_ccs.position;
    for (std::size_t t = 0; t < tops.size(); ++t) {
      const double horizontal = (table.in_plane(o) - tops[t].origin_in_plane).norm();
      const double vertical = std::abs(table.height(o) - tops[t].height_m);
      if (horizontal <= kHorizontalToleranceM && vertical <= kHeightToleranceM) pairs.push_back({horizontal, e, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.dist < b.dist; });
  std::vector<bool> est_used(scene.objects.size()), obj_used(tops.size());
  int right = 0;
  for (const Pair& p : pairs) {
    if (est_used[p.est] || obj_used[p.obj]) continue;
    est_used[p.est] = obj_used[p.obj] = true;
    ++right;
  }
  return right;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Tally {
  int objects = 0, found = 0, false_clusters = 0, estimates = 0, right = 0;
  std::vector<double> ms;
};

// --phase-shift X,Y: the organized cloud with X empty (NaN) columns added on the
// left and Y empty rows on the top, labels and colour with it (a camera whose
// image starts X, Y pixels earlier). Nothing of the scene changes; only where
// the organized path's every-step-th-pixel sub-grid falls on it. Unorganized
// clouds are returned as they are: they are shifted after their re-grid
// (regridded_shifted()).
vp::Cloud shifted(const vp::Cloud& in, std::vector<int>& labels, int dx, int dy) {
  if (in.height <= 1 || (dx == 0 && dy == 0)) return in;
  vp::Cloud out;
  out.width = in.width + static_cast<std::uint32_t>(dx);
  out.height = in.height + static_cast<std::uint32_t>(dy);
  out.intrinsics = in.intrinsics;
  if (out.intrinsics.valid()) out.intrinsics.cx += dx, out.intrinsics.cy += dy;
  const std::size_t n = static_cast<std::size_t>(out.width) * out.height;
  out.xyz.assign(3 * n, std::numeric_limits<float>::quiet_NaN());
  if (!in.rgb.empty()) out.rgb.assign(3 * n, 0);
  std::vector<int> out_labels(n, 0);
  for (std::uint32_t v = 0; v < in.height; ++v)
    for (std::uint32_t u = 0; u < in.width; ++u) {
      const std::size_t a = static_cast<std::size_t>(v) * in.width + u;
      const std::size_t b = static_cast<std::size_t>(v + dy) * out.width + u + dx;
      for (int k = 0; k < 3; ++k) out.xyz[3 * b + k] = in.xyz[3 * a + k];
      if (!in.rgb.empty())
        for (int k = 0; k < 3; ++k) out.rgb[3 * b + k] = in.rgb[3 * a + k];
      if (a < labels.size()) out_labels[b] = labels[a];
    }
  labels.swap(out_labels);
  return out;
}

// --phase-shift X,Y on an unorganized cloud: the re-grid perceive() would give
// it (regrid_unorganized with segment()'s options), with X empty columns on the
// left and Y empty rows on the top (RegridOptions::pad_left_px / pad_top_px):
// the analogue of shifted() for the grid the organized path works on.
// `labels` comes back per grid pixel (0 for holes), for --explain; the caller
// maps the estimate's indices back to the input's with `source`.
vp::RegriddedCloud regridded_shifted(const vp::Cloud& in, const std::vector<int>& input_labels, const vp::SegmenterConfig& config,
                                     int dx, int dy, std::vector<int>& labels) {
  vp::RegridOptions options;
  options.max_points = config.max_input_points;  // as segment() and perceive() pass it
  options.pad_left_px = static_cast<std::uint32_t>(dx);
  options.pad_top_px = static_cast<std::uint32_t>(dy);
  vp::RegriddedCloud grid = vp::regrid_unorganized(in.view(), options);
  labels.assign(grid.source.size(), 0);
  for (std::size_t px = 0; px < grid.source.size(); ++px)
    if (grid.source[px] != vp::RegriddedCloud::kHole && grid.source[px] < input_labels.size())
      labels[px] = input_labels[grid.source[px]];
  return grid;
}

}  // namespace

// --explain: what each false cluster of ours is made of (the labels under it).
void explain_false_clusters(const std::string& scene, const std::vector<int>& labels, const vp::SceneEstimate& estimate) {
  std::map<int, std::size_t> object_size;
  for (int l : labels)
    if (l >= 20) ++object_size[l / 10];
  for (const auto& o : estimate.objects) {
    std::map<int, std::size_t> count;  // object decade, 1 = table, 0 = unlabelled
    for (std::uint32_t i : o.indices) ++count[labels[i] >= 20 ? labels[i] / 10 : (labels[i] >= 1 ? 1 : 0)];
    int majority = 0;
    std::size_t majority_count = 0;
    for (const auto& [label, n] : count)
      if (n > majority_count) majority = label, majority_count = n;
    const double iou = majority >= 2 ? double(majority_count) / double(o.indices.size() + object_size[majority] - majority_count) : 0.0;
    if (iou >= 0.5) continue;
    std::printf("  %s: false cluster %u, %zu px, flags %u, %.0f%% %s (object of %zu px), IoU %.2f, dims %.3f x %.3f x %.3f m\n",
                scene.c_str(), o.id, o.indices.size(), o.quality_flags, 100.0 * majority_count / o.indices.size(),
                majority >= 2 ? ("object " + std::to_string(majority)).c_str() : majority == 1 ? "table" : "unlabelled",
                majority >= 2 ? object_size[majority] : 0, iou, o.dimensions_m.x(), o.dimensions_m.y(), o.dimensions_m.z());
  }
}

// --explain: what each cluster joined across an occluder is made of.
void explain_joins(const std::string& scene, const std::vector<int>& labels, const vp::Cloud& cloud,
                   const vp::SegmenterConfig& config) {
  const vp::Segmentation seg = vp::segment(cloud.view(), config);
  // VACGRASP_DUMP_DIR: a PPM per scene, the colour image dimmed, each cluster tinted (palette by index).
  if (const char* dump = std::getenv("VACGRASP_DUMP_DIR")) {
    std::vector<unsigned char> img(3 * cloud.width * cloud.height, 0);
    for (std::size_t i = 0; i < cloud.width * cloud.height; ++i)
      for (int k = 0; k < 3; ++k) img[3 * i + k] = cloud.rgb.empty() ? 0 : cloud.rgb[3 * i + k] / 3;
    static const unsigned char palette[8][3] = {{255, 0, 0},   {0, 255, 0},   {0, 0, 255},   {255, 255, 0},
                                               {255, 0, 255}, {0, 255, 255}, {255, 128, 0}, {128, 0, 255}};
    for (std::size_t c = 0; c < seg.clusters.size(); ++c)
      for (std::uint32_t i : seg.clusters[c].indices)
        for (int k = 0; k < 3; ++k) img[3 * i + k] = static_cast<unsigned char>(img[3 * i + k] / 2 + palette[c % 8][k] / 2);
    if (FILE* f = std::fopen((std::string(dump) + "/" + scene + ".ppm").c_str(), "wb")) {
      std::fprintf(f, "P6 %u %u 255\n", cloud.width, cloud.height);
      std::fwrite(img.data(), 1, img.size(), f);
      std::fclose(f);
    }
    // And 16-bit PGMs (big-endian, as the format says) for scripts: each
    // pixel's cluster index + 1 (0: none), its label decade (the truth object,
    // 1 table, 0 unlabelled) and its height.
    auto write_pgm16 = [&](const std::string& path, const std::vector<std::uint16_t>& v) {
      if (FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fprintf(f, "P5 %u %u 65535\n", cloud.width, cloud.height);
        for (std::uint16_t x : v) std::fputc(x >> 8, f), std::fputc(x & 0xff, f);
        std::fclose(f);
      }
    };
    std::vector<std::uint16_t> cluster_of(cloud.width * cloud.height, 0), decade(cloud.width * cloud.height, 0);
    for (std::size_t c = 0; c < seg.clusters.size(); ++c)
      for (std::uint32_t i : seg.clusters[c].indices) cluster_of[i] = static_cast<std::uint16_t>(c + 1);
    for (std::size_t i = 0; i < decade.size() && i < labels.size(); ++i)
      decade[i] = static_cast<std::uint16_t>(labels[i] >= 20 ? labels[i] / 10 : labels[i] >= 1 ? 1 : 0);
    write_pgm16(std::string(dump) + "/" + scene + "_clusters.pgm", cluster_of);
    write_pgm16(std::string(dump) + "/" + scene + "_labels.pgm", decade);
    // Height above the segmentation's table, mm + 1000 (0: no point).
    std::vector<std::uint16_t> height(cloud.width * cloud.height, 0);
    for (std::size_t i = 0; i < height.size(); ++i) {
      const Eigen::Vector3d q = cloud.view().point(i).cast<double>();
      if (q.allFinite() && seg.table_found)
        height[i] = static_cast<std::uint16_t>(std::clamp(1000.0 + 1000.0 * seg.table.distance(q), 1.0, 65535.0));
    }
    write_pgm16(std::string(dump) + "/" + scene + "_height.pgm", height);
    // The points themselves (x y z float32 per pixel, NaN for none, the machine's byte order).
    if (FILE* f = std::fopen((std::string(dump) + "/" + scene + "_xyz.f32").c_str(), "wb")) {
      std::fwrite(cloud.xyz.data(), sizeof(float), cloud.xyz.size(), f);
      std::fclose(f);
    }
  }
  // Each false cluster of the segmentation (IoU < 0.5 against every object): the
  // cluster holding most of the rest of its majority object (the "host"), how far
  // apart they are (3-D, working points) and their height ranges above the table.
  {
    std::map<int, std::size_t> object_size;
    for (int l : labels)
      if (l >= 20) ++object_size[l / 10];
    std::vector<std::map<int, std::size_t>> counts(seg.clusters.size());
    for (std::size_t c = 0; c < seg.clusters.size(); ++c)
      for (std::uint32_t i : seg.clusters[c].indices) ++counts[c][labels[i] >= 20 ? labels[i] / 10 : 0];
    auto heights = [&](const vp::Cluster& cl) {
      std::vector<double> h;
      for (const auto& p : cl.points) h.push_back(seg.table.distance(p.cast<double>()));
      std::sort(h.begin(), h.end());
      return std::pair<double, double>(h[h.size() / 50], h[h.size() - 1 - h.size() / 50]);
    };
    for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
      int majority = 0;
      std::size_t mc = 0;
      for (const auto& [l, n] : counts[c])
        if (n > mc) majority = l, mc = n;
      const double iou = majority ? double(mc) / double(seg.clusters[c].indices.size() + object_size[majority] - mc) : 0.0;
      if (iou >= 0.5) continue;
      std::size_t host = c, hc = 0;
      for (std::size_t d = 0; d < seg.clusters.size(); ++d)
        if (d != c && counts[d].count(majority) && counts[d][majority] > hc) host = d, hc = counts[d][majority];
      const auto hf = heights(seg.clusters[c]);
      std::printf("  %s: FALSE %zu: %zu px %zu pts obj %d (%.0f%%), h %.3f-%.3f, border %d, reason [%s]", scene.c_str(), c,
                  seg.clusters[c].indices.size(), seg.clusters[c].points.size(), majority, 100.0 * mc / seg.clusters[c].indices.size(),
                  hf.first, hf.second, seg.clusters[c].touches_border ? 1 : 0, seg.clusters[c].merge_reason.c_str());
      if (host != c) {
        double d2 = 1e9;
        for (const auto& p : seg.clusters[c].points)
          for (const auto& q : seg.clusters[host].points) d2 = std::min<double>(d2, (p - q).squaredNorm());
        const auto hh = heights(seg.clusters[host]);
        std::printf(" | host %zu: %zu px (%.0f%% obj %d), h %.3f-%.3f, gap %.1f mm", host, seg.clusters[host].indices.size(),
                    100.0 * hc / seg.clusters[host].indices.size(), majority, hh.first, hh.second, 1000 * std::sqrt(d2));
      }
      std::printf("\n");
    }
  }
  for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
    const vp::Cluster& cl = seg.clusters[c];
    const bool joined = cl.merge_reason.find("across an occluder") != std::string::npos;
    const bool side_wall = cl.merge_reason.find("side wall joined") != std::string::npos;
    const bool fragment = cl.merge_reason.find("fragment of one surface") != std::string::npos;
    if (!joined && !side_wall && !fragment && !std::getenv("VACGRASP_EXPLAIN_ALL")) continue;
    std::map<int, std::size_t> count;
    for (std::uint32_t i : cl.indices) ++count[labels[i] >= 20 ? labels[i] / 10 : (labels[i] >= 1 ? 1 : 0)];
    std::printf("  %s: %s cluster %zu, %zu px:", scene.c_str(), joined ? "joined" : side_wall ? "side-wall" : fragment ? "fragment" : "plain", c,
                cl.indices.size());
    for (const auto& [label, n] : count) std::printf(" %.0f%% %d", 100.0 * n / cl.indices.size(), label);
    std::printf(" (%s)\n", cl.merge_reason.c_str());
  }
}

// --origins: one line per labelled object (by object): its truth top, the
// estimate whose cluster overlaps it most (IoU), that estimate's origin error,
// and the truth rule applied to the cluster's own points ("rule on cluster"):
// when that is right and the estimate is not, the origin choice is at fault,
// not the cluster.
void explain_origins(const std::string& scene, const vp::Cloud& cloud, const std::vector<int>& labels,
                     const vp::SceneEstimate& estimate, const std::vector<TruthTop>& tops, const vg_test::LabelledTable& table) {
  std::map<int, std::vector<std::uint32_t>> objects;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 20 && cloud.view().point(i).allFinite()) objects[labels[i] / 10].push_back(static_cast<std::uint32_t>(i));
  // VACGRASP_DUMP_DIR: <scene>_origins.ppm, the colour image dimmed, each truth
  // top region green, each estimate's top surface red, its origin a white
  // cross, the truth origin a yellow one (pinhole intrinsics fitted to the cloud).
  const char* dump = std::getenv("VACGRASP_DUMP_DIR");
  std::vector<unsigned char> img;
  double fx = 0, cx = 0, fy = 0, cy = 0;
  auto plot = [&](const Eigen::Vector3d& q, int r, int g, int b, int size) {
    if (!(q.z() > 0)) return;
    const long u = std::lround(fx * q.x() / q.z() + cx), v = std::lround(fy * q.y() / q.z() + cy);
    for (long d = -size; d <= size; ++d)
      for (const auto& [a, bb] : {std::pair<long, long>{u + d, v}, std::pair<long, long>{u, v + d}}) {
        if (a < 0 || bb < 0 || a >= long(cloud.width) || bb >= long(cloud.height)) continue;
        unsigned char* px = &img[3 * (bb * cloud.width + a)];
        px[0] = r, px[1] = g, px[2] = b;
      }
  };
  if (dump) {
    img.assign(3 * cloud.width * cloud.height, 0);
    for (std::size_t i = 0; i < cloud.width * cloud.height; ++i)
      for (int k = 0; k < 3; ++k) img[3 * i + k] = cloud.rgb.empty() ? 0 : cloud.rgb[3 * i + k] / 3;
    // col = fx x / z + cx, row = fy y / z + cy: least squares over the finite points.
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero(), B = Eigen::Matrix2d::Zero();
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    for (std::size_t i = 0; i < cloud.width * cloud.height; i += 7) {
      const Eigen::Vector3d q = cloud.view().point(i).cast<double>();
      if (!q.allFinite() || q.z() <= 0) continue;
      const Eigen::Vector2d rx(q.x() / q.z(), 1.0), ry(q.y() / q.z(), 1.0);
      A += rx * rx.transpose(), a += rx * double(i % cloud.width);
      B += ry * ry.transpose(), b += ry * double(i / cloud.width);
    }
    const Eigen::Vector2d sx = A.ldlt().solve(a), sy = B.ldlt().solve(b);
    fx = sx(0), cx = sx(1), fy = sy(0), cy = sy(1);
    for (const auto& o : estimate.objects)
      for (const auto& q : o.top_surface_points_scs) {
        const Eigen::Vector3d w = o.scs_in_ccs.rotation * q.cast<double>() + o.scs_in_ccs.position;
        plot(w, 255, 0, 0, 0);
      }
  }
  std::size_t t = 0;
  for (const auto& [id, pix] : objects) {
    const TruthTop& top = tops[t++];
    if (dump) {
      for (std::uint32_t i : pix) {
        const Eigen::Vector3d q = cloud.view().point(i).cast<double>();
        if (table.height(q) >= top.height_m - kTopBandM) img[3 * i + 1] = std::max<unsigned char>(img[3 * i + 1], 160);
      }
      // The truth origin: in the table plane at the top height.
      const Eigen::Vector3d o = top.origin_in_plane.x() * table.u + top.origin_in_plane.y() * table.v +
                                (top.height_m - table.d) * table.normal;
      plot(o, 255, 255, 0, 4);
    }
    std::vector<char> in(labels.size(), 0);
    for (std::uint32_t i : pix) in[i] = 1;
    double best_iou = 0;
    int best = -1;
    for (std::size_t e = 0; e < estimate.objects.size(); ++e) {
      std::size_t inter = 0;
      for (std::uint32_t i : estimate.objects[e].indices) inter += in[i];
      const double iou = double(inter) / double(pix.size() + estimate.objects[e].indices.size() - inter);
      if (iou > best_iou) best_iou = iou, best = static_cast<int>(e);
    }
    if (best < 0) {
      std::printf("  %s obj %d: cut %d, no cluster\n", scene.c_str(), id, top.cut);
      continue;
    }
    const vp::ObjectEstimate& o = estimate.objects[best];
    const Eigen::Vector3d p = o.scs_in_ccs.position;
    const double dxy = (table.in_plane(p) - top.origin_in_plane).norm(), dz = table.height(p) - top.height_m;
    // The truth rule on the cluster's points.
    std::vector<double> h;
    std::vector<Eigen::Vector3d> pts;
    for (std::uint32_t i : o.indices) {
      const Eigen::Vector3d q = cloud.view().point(i).cast<double>();
      if (!q.allFinite()) continue;
      pts.push_back(q);
      h.push_back(table.height(q));
    }
    std::vector<double> sorted = h;
    std::sort(sorted.begin(), sorted.end());
    const double ctop = sorted.empty() ? 0 : sorted[static_cast<std::size_t>(kTopPercentile * (sorted.size() - 1))];
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    int cn = 0;
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (h[k] >= ctop - kTopBandM) c += table.in_plane(pts[k]), ++cn;
    if (cn) c /= cn;
    const double rxy = (c - top.origin_in_plane).norm(), rz = ctop - top.height_m;
    const bool ok = dxy <= kHorizontalToleranceM && std::abs(dz) <= kHeightToleranceM;
    const bool rule_ok = rxy <= kHorizontalToleranceM && std::abs(rz) <= kHeightToleranceM;
    std::printf("  %s obj %d: %s cut %d, %zu px, IoU %.2f, flags %u, dims %.3f x %.3f x %.3f, origin off %.1f mm / %+.1f mm;"
                " rule on cluster off %.1f mm / %+.1f mm%s\n",
                scene.c_str(), id, ok ? "RIGHT" : "WRONG", top.cut, pix.size(), best_iou, o.quality_flags, o.dimensions_m.x(),
                o.dimensions_m.y(), o.dimensions_m.z(), 1e3 * dxy, 1e3 * dz, 1e3 * rxy, 1e3 * rz,
                ok ? "" : (best_iou < 0.5 ? " [cluster]" : rule_ok ? " [origin choice]" : " [cluster top]"));
  }
  if (dump) {
    for (const auto& o : estimate.objects) plot(o.scs_in_ccs.position, 255, 255, 255, 4);
    if (FILE* f = std::fopen((std::string(dump) + "/" + scene + "_origins.ppm").c_str(), "wb")) {
      std::fprintf(f, "P6 %u %u 255\n", cloud.width, cloud.height);
      std::fwrite(img.data(), 1, img.size(), f);
      std::fclose(f);
    }
  }
}

int main(int argc, char** argv) {
  bool explain = false, origins = false, no_split = false, no_join = false, no_side_walls = false, no_fragments = false;
  bool pcl = true, no_regrid = false;
  bool mixed_filter = vp::MixedPixelFilterConfig{}.enabled;
  int repeat = 1;
  int shift_x = 0, shift_y = 0;
  std::string dir = std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";
  for (int a = 1; a < argc; ++a) {
    if (std::string(argv[a]) == "--explain") explain = true;
    else if (std::string(argv[a]) == "--origins") origins = true;  // per-object origin errors (explain_origins)
    else if (std::string(argv[a]) == "--no-split") no_split = true;  // split_touching off: what the splits cost
    else if (std::string(argv[a]) == "--no-join") no_join = true;    // join_occluded off: what the join does
    else if (std::string(argv[a]) == "--no-side-walls") no_side_walls = true;  // attach_side_walls off
    else if (std::string(argv[a]) == "--no-fragments") no_fragments = true;    // join_surface_fragments off
    else if (std::string(argv[a]) == "--no-regrid") no_regrid = true;  // regrid_unorganized off: the voxel path as before
    else if (std::string(argv[a]) == "--no-pcl") pcl = false;  // ours only (the classic chain takes 20x longer)
    else if (std::string(argv[a]) == "--mixed-pixel-filter") mixed_filter = true;  // before / after the filter
    else if (std::string(argv[a]) == "--no-mixed-pixel-filter") mixed_filter = false;
    else if (std::string(argv[a]) == "--phase-shift" && a + 1 < argc) {
      // X,Y: empty columns / rows added on the left / top of organized clouds
      // (shifted()) and of an unorganized cloud's re-grid (regridded_shifted()).
      if (std::sscanf(argv[++a], "%d,%d", &shift_x, &shift_y) != 2 || shift_x < 0 || shift_y < 0 || shift_x > 64 || shift_y > 64) {
        std::fprintf(stderr, "--phase-shift: expected X,Y with 0 <= X, Y <= 64, got %s\n", argv[a]);
        return 2;
      }
    } else if (std::string(argv[a]) == "--repeat" && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else dir = argv[a];
  }
  if (!std::filesystem::is_directory(dir)) {
    std::printf("mOSD data not found at %s: skipped\n", dir.c_str());
    return 0;
  }
  std::vector<std::string> scenes;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".pcd") scenes.push_back(e.path().stem().string());
  std::sort(scenes.begin(), scenes.end());
  const char* methods[] = {"organized", "pcl_classic"};
  std::map<std::string, Tally> tally[2][2];  // per method, per grouping (object, part), per category ("all" too)
  std::printf("| scene | category | objects | %s found/false | origin right/estimates | ms | %s found/false | origin right/estimates | ms |\n",
              methods[0], methods[1]);
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& name : scenes) {
    const std::string path = dir + "/" + name + ".pcd";
    std::vector<int> labels = vp::read_pcd_labels(path);
    const vp::Cloud cloud = shifted(vp::read_cloud_file(path, {}, 0.001), labels, shift_x, shift_y);
    vg_test::LabelledTable table;
    if (labels.size() != cloud.xyz.size() / 3 || !vg_test::fit_labelled_table(cloud, labels, table)) {
      std::printf("| %s | skipped: no labels or no table labels | | | | | | | |\n", name.c_str());
      continue;
    }
    const std::string category = category_of(name);
    const int sx = cloud.height > 1 ? shift_x : 0, sy = cloud.height > 1 ? shift_y : 0;
    if (std::getenv("VACGRASP_PRINT_STEP")) {
      // The organized path's pixel step (segment.cc: floor(leaf fx / median depth)).
      std::vector<float> z;
      for (std::size_t i = 2; i < cloud.xyz.size(); i += 3)
        if (std::isfinite(cloud.xyz[i])) z.push_back(std::abs(cloud.xyz[i]));
      std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
      const double fx = cloud.intrinsics.valid() ? cloud.intrinsics.fx : 525.0;
      std::fprintf(stderr, "%s step %d (median z %.3f m)\n", name.c_str(),
                   z.empty() ? 0 : std::max(1, static_cast<int>(std::floor(vp::SegmenterConfig{}.leaf_size_m * fx / z[z.size() / 2]))),
                   z.empty() ? 0.0 : z[z.size() / 2]);
    }
    const ImagePlace place = image_place(cloud, vp::SegmenterConfig{});
    const std::vector<TruthTop> object_tops = truth_tops(cloud, labels, table, vg_test::Grouping::kObject, sx, sy, place);
    std::printf("| %s | %s | %zu ", name.c_str(), category.c_str(), object_tops.size());
    for (int m = 0; m < (pcl ? 2 : 1); ++m) {
      vp::PerceptionConfig config;
      config.segmenter.method = methods[m];
      config.segmenter.split_touching = !no_split;
      config.segmenter.join_occluded = !no_join;
      config.segmenter.attach_side_walls = !no_side_walls;
      config.segmenter.join_surface_fragments = !no_fragments;
      config.segmenter.regrid_unorganized = !no_regrid;
      config.mixed_pixels.enabled = mixed_filter;
      // Time: the least thread CPU time of `repeat` runs (what one core spends,
      // nearly independent of what else the machine runs).
      // An unorganized cloud at a phase shift: re-gridded here with the shift
      // (regridded_shifted()), perceived as the organized grid, the indices
      // mapped back to the input's as perceive() maps them. At 0,0 (and when the
      // re-grid refuses) perceive() gets the input as it is.
      std::vector<int> grid_labels;
      vp::RegriddedCloud grid;
      const double regrid_t0 = thread_cpu_ms();
      const bool own_grid = (shift_x != 0 || shift_y != 0) && cloud.height <= 1 && config.segmenter.method == "organized" &&
                            config.segmenter.regrid_unorganized &&
                            (grid = regridded_shifted(cloud, labels, config.segmenter, shift_x, shift_y, grid_labels)).ok;
      const double regrid_ms = own_grid ? thread_cpu_ms() - regrid_t0 : 0.0;  // in the time, as in perceive()
      const vp::Cloud& perceived = own_grid ? grid.cloud : cloud;
      vp::SceneEstimate scene;
      double cpu_ms = 1e300;
      for (int r = 0; r < repeat; ++r) {
        const double t0 = thread_cpu_ms();
        scene = vp::perceive(perceived.view(), config);
        cpu_ms = std::min(cpu_ms, thread_cpu_ms() - t0 + regrid_ms);
      }
      if (own_grid) {
        for (vp::ObjectEstimate& o : scene.objects) {
          for (std::uint32_t& i : o.indices) i = grid.source[i];
          std::sort(o.indices.begin(), o.indices.end());
        }
      }
      std::vector<std::vector<std::uint32_t>> clusters;
      for (const auto& o : scene.objects) clusters.push_back(o.indices);
      int object_found = 0, object_false = 0, object_right = 0;
      for (int g = 0; g < 2; ++g) {
        const auto grouping = g == 0 ? vg_test::Grouping::kObject : vg_test::Grouping::kPart;
        const std::vector<TruthTop> tops = g == 0 ? object_tops : truth_tops(cloud, labels, table, grouping, sx, sy, place);
        const vg_test::SegmentationScore seg = vg_test::score_segmentation(labels, clusters, grouping);
        const int right = origins_right(scene, tops, table);
        // Per category, and per category of the data set's learn and test halves
        // (thresholds may be chosen on learn scenes only: test is the unseen half).
        const std::string half = name.rfind("learn", 0) == 0 ? "learn" : "test";
        for (const std::string& key : {category, std::string("all"), half + " " + category, half + " all"}) {
          Tally& t = tally[m][g][key];
          t.objects += static_cast<int>(tops.size());
          t.found += seg.found;
          t.false_clusters += seg.false_clusters;
          t.estimates += static_cast<int>(scene.objects.size());
          t.right += right;
          t.ms.push_back(cpu_ms);
        }
        if (g == 0) object_found = seg.found, object_false = seg.false_clusters, object_right = right;
      }
      // How far the table the method found is from the labelled table (angle between the normals).
      const double table_deg =
          scene.table_found ? std::acos(std::min(1.0, std::abs(scene.table.normal.dot(table.normal)))) * 180.0 / M_PI : 180.0;
      if (std::getenv("VACGRASP_PRINT_STEP") && scene.table_found) {
        // The found table against the labelled one: angle, and the mean height of
        // the table-labelled points above the found plane.
        double sum = 0;
        std::size_t count = 0;
        for (std::size_t i = 0; i < labels.size(); ++i) {
          const Eigen::Vector3d q = cloud.view().point(i).cast<double>();
          if (labels[i] >= 1 && labels[i] <= 9 && q.allFinite()) sum += scene.table.distance(q), ++count;
        }
        std::fprintf(stderr, "%s table %.2f deg, labelled table %+.1f mm above it\n", name.c_str(), table_deg,
                     count ? 1e3 * sum / static_cast<double>(count) : 0.0);
      }
      if (explain && m == 0) explain_false_clusters(name, labels, scene);
      if (explain && m == 0) explain_joins(name, own_grid ? grid_labels : labels, perceived, config.segmenter);
      if (origins && m == 0) explain_origins(name, cloud, labels, scene, object_tops, table);
      std::printf("| %d/%d | %d/%zu | %.1f%s ", object_found, object_false, object_right, scene.objects.size(),
                  cpu_ms, table_deg > 3.0 ? " (table off)" : "");
    }
    std::printf("|\n");
  }
  for (int m = 0; m < (pcl ? 2 : 1); ++m) for (int g = 0; g < 2; ++g) {
    std::printf("\n%s, truth by %s (segment level: found = found / truth segments, false = false clusters per truth segment;\n"
                "origin level: recall = right / truth segments, precision = right / estimates)\n\n",
                methods[m], g == 0 ? "object (label decade)" : "part (label; the data set's model-free protocol)");
    std::printf("| category | scenes | objects | found | false per object | origin recall | origin precision | p50 CPU ms | p90 CPU ms |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (auto& [category, t] : tally[m][g]) {
      std::sort(t.ms.begin(), t.ms.end());
      auto pct = [&](double q) { return t.ms.empty() ? 0.0 : t.ms[static_cast<std::size_t>(q * (t.ms.size() - 1))]; };
      std::printf("| %s | %zu | %d | %.2f | %.2f | %.2f | %.2f | %.1f | %.1f |\n", category.c_str(), t.ms.size(),
                  t.objects, t.objects ? double(t.found) / t.objects : 0.0,
                  t.objects ? double(t.false_clusters) / t.objects : 0.0, t.objects ? double(t.right) / t.objects : 0.0,
                  t.estimates ? double(t.right) / t.estimates : 0.0, pct(0.5), pct(0.9));
    }
  }
  return 0;
}
