// The grasp origin on partly visible tops (issue 13, docs/perception.md
// "Partly visible tops"): synthetic clusters seen from straight above (table
// z = 1.05 m in CCS, normal towards the camera), and a standing cylinder
// rendered by the test scene's camera.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "cluster_geometry.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;

namespace {

constexpr double kTableZ = 1.05;
const vp::Plane kTable{{0, 0, -1}, kTableZ};  // z = 1.05, normal towards the camera
constexpr double kSpacing = 0.003;           // sample spacing of the synthetic tops, m

// A flat top at height h above the table, sampled where keep(x, y) holds.
template <typename Keep>
void add_top(vp::Cluster& c, double x0, double x1, double y0, double y1, double h, Keep keep) {
  for (double x = x0; x <= x1 + 1e-9; x += kSpacing)
    for (double y = y0; y <= y1 + 1e-9; y += kSpacing)
      if (keep(x, y)) c.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(kTableZ - h));
}

// A bowl centred at (cx, cy): a 5 mm rim at radius 7 cm, 9 cm high, its inner
// wall falling away below the rim and its bottom far below; with lip_m > 0 a
// flat lip lip_m square at the rim's height on its +x side (a handle's root).
vp::Cluster bowl(double cx, double cy, double lip_m = 0) {
  vp::Cluster c;
  for (double x = -0.09; x <= 0.09; x += kSpacing)
    for (double y = -0.09; y <= 0.09; y += kSpacing) {
      const double r = std::hypot(x, y);
      double h = -1;
      if ((r >= 0.070 && r <= 0.075) || (std::abs(x - 0.075) <= 0.5 * lip_m && std::abs(y) <= 0.5 * lip_m)) h = 0.09;  // the rim, the lip
      else if (r >= 0.055 && r < 0.070) h = 0.09 - 3.0 * (0.070 - r);  // the inner wall, steep
      else if (r < 0.055) h = 0.01;                                // the bottom inside
      if (h > 0) c.points.emplace_back(static_cast<float>(cx + x), static_cast<float>(cy + y), static_cast<float>(kTableZ - h));
    }
  return c;
}

double angle_to_up_deg(const vp::ObjectEstimate& o) {
  return std::acos(std::min(1.0, o.scs_in_ccs.rotation.col(2).dot(Eigen::Vector3d(0, 0, -1)))) * 180 / M_PI;
}

}  // namespace

// A 24 x 10 cm box top, 7 cm high, whose middle (x in [-3, 5] cm) a nearer
// object hides: two pieces of 9 and 7 cm. The origin is the visible area's
// centroid (x = -0.5 cm), not the largest piece's (-7.5 cm), and both pieces
// are on the published surface.
TEST(VisibleTop, AnOccludedBoxTopInTwoPiecesGetsItsOriginAtTheVisibleAreasCentroid) {
  vp::Cluster c;
  add_top(c, -0.12, 0.12, -0.05, 0.05, 0.07, [](double x, double) { return x < -0.03 || x > 0.05; });
  const vp::ObjectEstimate o = vp::estimate_object(c, kTable, {});
  const Eigen::Vector3d p = o.scs_in_ccs.position;
  EXPECT_NEAR(p.x(), -0.005, 0.003);
  EXPECT_NEAR(p.y(), 0.0, 0.002);
  EXPECT_NEAR(p.z(), kTableZ - 0.07, 0.001);
  EXPECT_LT(angle_to_up_deg(o), 0.5);
  bool left = false, right = false;
  for (const auto& q : o.top_surface_points_scs) {
    const double x = p.x() + (o.scs_in_ccs.rotation * q.cast<double>()).x();
    left |= x < -0.06, right |= x > 0.07;
  }
  EXPECT_TRUE(left && right) << "both pieces are on the published surface";
}

// A 10 x 10 cm top cut by the image border at x = 7 cm: the origin is the
// middle of the visible part (x = 3.45 cm between the samples at 0 and 6.9),
// not of the object's extent that the border hides (x = 5 cm), and the
// cluster keeps its flag.
TEST(VisibleTop, ABorderCutTopGetsItsOriginOnItsVisiblePartAndTheFlag) {
  vp::Cluster c;
  c.touches_border = true;
  add_top(c, 0.0, 0.1, 0.0, 0.1, 0.05, [](double x, double) { return x < 0.07; });
  const vp::ObjectEstimate o = vp::estimate_object(c, kTable, {});
  EXPECT_TRUE(o.quality_flags & vp::kCutByBorder);
  const Eigen::Vector3d p = o.scs_in_ccs.position;
  EXPECT_NEAR(p.x(), 0.0345, 0.002);
  EXPECT_NEAR(p.y(), 0.05, 0.002);
  EXPECT_NEAR(p.z(), kTableZ - 0.05, 0.001);
}

// A bowl: a 5 mm rim at radius 7 cm, 9 cm high, its inner wall falling away
// below the rim and its bottom far below. The top is the rim: the origin is
// the rim's centre at the rim's height, the normal the table's, not a plane
// fitted to a few flat cells of the rim, and the top is not flagged tilted.
TEST(VisibleTop, AContainersRimGetsItsOriginAtTheRimCentreWithTheTableNormal) {
  const double cx = 0.02, cy = -0.01;
  const vp::ObjectEstimate o = vp::estimate_object(bowl(cx, cy), kTable, {});
  const Eigen::Vector3d p = o.scs_in_ccs.position;
  EXPECT_NEAR(p.x(), cx, 0.003);
  EXPECT_NEAR(p.y(), cy, 0.003);
  EXPECT_NEAR(p.z(), kTableZ - 0.09, 0.002);
  EXPECT_LT(angle_to_up_deg(o), 0.5);
  EXPECT_FALSE(o.quality_flags & vp::kTiltedTop);
}

// A standing cylinder (a can, 8 cm across, 12 cm high) seen obliquely by the
// test scene's Kinect-like camera, its wall visible on one side: the origin
// stays at the centre of its top disc.
TEST(VisibleTop, AStandingCylinderSeenFromAboveGetsItsOriginAtTheCentreOfItsTop) {
  vg_test::Shape s;
  s.kind = vg_test::Shape::kStandingCylinder;
  s.size = {0.08, 0.08, 0.12};
  s.center_xy = {0.02, -0.01};
  vg_test::Scene scene;
  scene.shapes = {s};
  scene.noise_sigma_at_1m = 0.0015;
  const vp::SceneEstimate e = vp::perceive(vg_test::render(scene).view(), {});
  ASSERT_EQ(e.objects.size(), 1u) << e.status;
  EXPECT_LT(1000 * (e.objects[0].scs_in_ccs.position - scene.to_ccs(s.top_center_world())).norm(), 3.0);
}

// A cluster that may hold two objects (merged suspected) keeps the largest
// flat region as its top: two tops side by side are not one top.
TEST(VisibleTop, FlatRegionsOfAMergedClusterAreNotJoined) {
  namespace vd = vacgrasp::perception::detail;
  std::vector<vd::TopBandPoint> band;
  for (int k = 0; k < 40; ++k) band.push_back({0, k, {0.003 * k, 0}});
  for (int k = 0; k < 10; ++k) band.push_back({1, 100 + k, {0.3 + 0.003 * k, 0}});
  const vd::VisibleTop merged = vd::visible_top(band, 2, 0, 4, false);
  EXPECT_EQ(merged.pieces, 1);
  EXPECT_NEAR(merged.centroid.x(), 0.003 * 19.5, 1e-9);
  const vd::VisibleTop one = vd::visible_top(band, 2, 0, 4, true);
  EXPECT_EQ(one.pieces, 2);
  EXPECT_NEAR(one.centroid.x(), (0.003 * 19.5 * 40 + (0.3 + 0.003 * 4.5) * 10) / 50, 1e-9);
  EXPECT_FALSE(one.rim);
}

// visible_top() counts distinct cells and sums per cell from sorted arrays (no
// std::set / std::map per call): the same pieces, rim and, bit for bit, the same
// centroid as the per-region sets and the cell map it replaced (kept here as the
// reference), on bands of many regions whose points come in no cell order.
TEST(VisibleTop, SortedCellsGiveWhatTheSetsAndTheCellMapGave) {
  namespace vd = vacgrasp::perception::detail;
  auto reference = [](const std::vector<vd::TopBandPoint>& band, int regions, int largest, std::size_t min_cells, bool join) {
    vd::VisibleTop out;
    out.region_in_top.assign(static_cast<std::size_t>(std::max(0, regions)), 0);
    if (largest < 0 || largest >= regions) return out;
    std::vector<std::set<int>> cells(out.region_in_top.size());
    for (const auto& p : band)
      if (p.region >= 0 && p.region < regions) cells[p.region].insert(p.cell);
    for (int r = 0; r < regions; ++r) {
      const bool piece = r == largest || (join && cells[r].size() >= min_cells);
      out.region_in_top[r] = piece;
      out.pieces += piece;
    }
    auto in_top = [&](const vd::TopBandPoint& p) { return p.region >= 0 && p.region < regions && out.region_in_top[p.region]; };
    const auto in_pieces = static_cast<std::size_t>(std::count_if(band.begin(), band.end(), in_top));
    out.rim = join && 2 * in_pieces < band.size();
    std::map<int, std::pair<Eigen::Vector2d, int>> per_cell;
    for (const auto& p : band) {
      if (!out.rim && !in_top(p)) continue;
      auto& c = per_cell.try_emplace(p.cell, Eigen::Vector2d::Zero(), 0).first->second;
      c.first += p.xy;
      ++c.second;
    }
    for (const auto& [cell, sum] : per_cell) out.centroid += sum.first / sum.second;
    out.cells = per_cell.size();
    if (out.cells > 0) out.centroid /= static_cast<double>(out.cells);
    return out;
  };
  std::mt19937 rng(13);
  for (int trial = 0; trial < 200; ++trial) {
    const int regions = 1 + static_cast<int>(rng() % 6), cells = 5 + static_cast<int>(rng() % 80);
    std::vector<int> region_of_cell(static_cast<std::size_t>(cells));
    for (int& r : region_of_cell) r = static_cast<int>(rng() % (regions + 1)) - 1;  // -1: not flat
    std::vector<vd::TopBandPoint> band(10 + rng() % 400);
    std::uniform_real_distribution<double> xy(-0.1, 0.1);
    // Every third trial spreads the cells far apart (the cells' span beyond
    // what visible_top's counting sort takes: its sorting path), one in six
    // near the largest int.
    const int spread = trial % 3 == 1 ? 1000 : 1;
    const int offset = trial % 6 == 4 ? 2147483647 - 1000 * cells : 0;
    for (auto& p : band) {
      p.cell = offset + spread * static_cast<int>(rng() % static_cast<unsigned>(cells));
      p.region = region_of_cell[static_cast<std::size_t>((p.cell - offset) / spread)];
      p.xy = Eigen::Vector2d(xy(rng), xy(rng));
    }
    const int largest = static_cast<int>(rng() % static_cast<unsigned>(regions));
    for (bool join : {true, false}) {
      const vd::VisibleTop got = vd::visible_top(band, regions, largest, 4, join);
      const vd::VisibleTop want = reference(band, regions, largest, 4, join);
      ASSERT_EQ(got.region_in_top, want.region_in_top) << trial;
      ASSERT_EQ(got.pieces, want.pieces) << trial;
      ASSERT_EQ(got.rim, want.rim) << trial;
      ASSERT_EQ(got.cells, want.cells) << trial;
      ASSERT_EQ(got.centroid.x(), want.centroid.x()) << trial;  // exact: the same sums in the same order
      ASSERT_EQ(got.centroid.y(), want.centroid.y()) << trial;
    }
  }
}

// A lying bottle seen from straight above: a body 6.3 cm across and 16 cm
// long (x in [-8, 8] cm) and, on its axis, a neck and cap 4.4 cm across and
// 2.5 cm long (x in [8, 10.5] cm), whose crest is 9.5 mm below the body's
// (below the 8 mm top band) and dense enough to count in the length. The top a
// cup seals on is the body's crest: the origin goes to its middle (x = 0) at
// the body's crest height, not to the middle of the whole length (x = 1.25 cm,
// towards the neck).
TEST(VisibleTop, ALyingBottlesOriginIsTheMiddleOfItsBodysCrestNotOfItsLength) {
  constexpr double kBodyR = 0.0315, kNeckR = 0.022, kY = 0.01;
  vp::Cluster c;
  auto add_section = [&](double x0, double x1, double r) {
    for (double x = x0; x <= x1 + 1e-9; x += kSpacing)
      for (double a = -M_PI / 2; a <= M_PI / 2 + 1e-9; a += kSpacing / r)  // the upper half, the part seen from above
        c.points.emplace_back(static_cast<float>(x), static_cast<float>(kY + r * std::sin(a)),
                              static_cast<float>(kTableZ - (kBodyR + r * std::cos(a))));
  };
  add_section(-0.08, 0.08, kBodyR);
  add_section(0.08 + kSpacing, 0.105, kNeckR);
  const vp::ObjectEstimate o = vp::estimate_object(c, kTable, {});
  EXPECT_NEAR(o.dimensions_m.z(), 2 * kBodyR, 0.002) << "the body's diameter: a lying cylinder";
  const Eigen::Vector3d p = o.scs_in_ccs.position;
  EXPECT_NEAR(p.x(), 0.0, 0.004);
  EXPECT_NEAR(p.y(), kY, 0.002);
  EXPECT_NEAR(p.z(), kTableZ - 2 * kBodyR, 0.002);
}

// A bowl with a 2 cm flat lip on its rim, in a cluster flagged
// MERGED_SUSPECTED (the segmenter could not rule out a second object in it). A
// merged cluster keeps its largest flat region as its top only when that
// region is a plate; here the flat region is the lip, far less than half the
// top band, so the top is the band: the origin is near the rim's centre (the
// lip's area pulls it 1 cm its way), not on the lip 7.5 cm away.
TEST(VisibleTop, AMergedClustersTopWithoutAPlateIsItsWholeBandNotItsLargestSpeck) {
  const double cx = 0.02, cy = -0.01;
  vp::Cluster c = bowl(cx, cy, 0.02);
  c.merged_suspected = true;
  const vp::ObjectEstimate o = vp::estimate_object(c, kTable, {});
  EXPECT_TRUE(o.quality_flags & vp::kMergedSuspected);
  const Eigen::Vector3d p = o.scs_in_ccs.position;
  EXPECT_LT(std::hypot(p.x() - cx, p.y() - cy), 0.015) << "origin at " << p.transpose();
  EXPECT_NEAR(p.z(), kTableZ - 0.09, 0.002);
}

// A box top (30 x 20 cm, 6 cm high) with a bar (6 x 22 x 4 cm) lying across its
// middle, seen obliquely by the test scene's camera: the top shows as two
// pieces at one height, joined in the image by the box's front wall. Two
// disjoint tops at one height are evidence of two objects, but here the gap
// between them is hidden by the bar, a nearer object: one top, not flagged
// merged, its origin at the visible pieces' centroid (the box's middle across
// the bar), not in the middle of one piece (7.5 cm to the side).
TEST(VisibleTop, ATopCutInTwoByAnObjectLyingAcrossItIsOneTopNotAMerge) {
  vg_test::Shape box;
  box.size = {0.30, 0.20, 0.06};
  box.center_xy = {0.0, 0.02};
  vg_test::Shape bar;
  bar.size = {0.06, 0.22, 0.04};
  bar.center_xy = {0.0, 0.02};
  bar.base_z = 0.06;
  vg_test::Scene scene;
  scene.shapes = {box, bar};
  scene.noise_sigma_at_1m = 0.0015;
  const vp::Cloud cloud = vg_test::render(scene);
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  ASSERT_TRUE(seg.table_found) << seg.status;
  const std::vector<vp::ObjectEstimate> objects = vp::estimate_objects(seg, cloud.view(), {});
  const Eigen::Vector3d top = scene.to_ccs(box.top_center_world());
  int boxes = 0;
  for (std::size_t c = 0; c < objects.size(); ++c) {
    const vp::ObjectEstimate& o = objects[c];
    if (o.dimensions_m.x() < 0.25) continue;  // the bar
    ++boxes;
    EXPECT_FALSE(seg.clusters[c].merged_suspected) << seg.clusters[c].merge_reason;
    EXPECT_EQ(o.quality_flags & vp::kMergedSuspected, 0u);
    EXPECT_LT(1000 * (o.scs_in_ccs.position - top).norm(), 10.0) << "the origin between the pieces, on the top";
    bool left = false, right = false;
    for (const auto& q : o.top_surface_points_scs) {
      const Eigen::Vector3d w = scene.T_world_ccs() * (o.scs_in_ccs.position + o.scs_in_ccs.rotation * q.cast<double>());
      left |= w.x() < -0.06, right |= w.x() > 0.06;
    }
    EXPECT_TRUE(left && right) << "both pieces are on the published surface";
  }
  EXPECT_EQ(boxes, 1) << "the box is one cluster";
}
