// Per-stage timing of the perception on a 640x480 organized cloud with three
// objects (box, lying cylinder, standing cylinder; analytic ray-cast with
// Kinect-like noise), next to the classic PCL pipeline of the paper
// (PassThrough, VoxelGrid, SACSegmentation, EuclideanClusterExtraction,
// ConcaveHull + PCA), built and run in this same binary on the same cloud.
// Also scores both against the exact geometry. Single-threaded code: run it
// pinned to one core (bench/run_all.sh uses taskset -c 0).
//
//   perception_speed_bench [repetitions=50]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pcl/common/centroid.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_types.h>
#include <pcl/surface/concave_hull.h>

#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Accuracy {
  int matched = 0;
  double centroid_err_mm = 0, top_err_mm = 0, dims_err_mm = 0, yaw_err_deg = 0;
};

// Matches estimates to the truth by nearest centroid; mean errors over the matched.
Accuracy score(const vg_test::Scene& sc, const std::vector<vp::ObjectEstimate>& objs) {
  Accuracy a;
  for (const vg_test::Shape& s : sc.shapes) {
    const Eigen::Vector3d c = sc.to_ccs(s.centroid_world());
    const vp::ObjectEstimate* best = nullptr;
    for (const auto& o : objs)
      if (!best || (o.g_obj_ccs - c).norm() < (best->g_obj_ccs - c).norm()) best = &o;
    if (!best || (best->g_obj_ccs - c).norm() > 0.05) continue;
    ++a.matched;
    if (std::getenv("VG_BENCH_VERBOSE")) {
      const Eigen::Vector3d dt = best->scs_in_ccs.position - sc.to_ccs(s.top_center_world());
      const Eigen::Vector3d dc = best->g_obj_ccs - c;
      const Eigen::Matrix3d Rw = sc.T_world_ccs().linear();
      const Eigen::Vector3d dtw = Rw * dt, dcw = Rw * dc;
      std::printf("  shape %d: top err world [%.1f %.1f %.1f] mm, centroid err world [%.1f %.1f %.1f] mm, dims [%.1f %.1f %.1f] mm, fill %.3f vol %.1f%% flags %u\n",
                  static_cast<int>(s.kind), 1000 * dtw.x(), 1000 * dtw.y(), 1000 * dtw.z(), 1000 * dcw.x(), 1000 * dcw.y(), 1000 * dcw.z(),
                  1000 * best->dimensions_m.x(), 1000 * best->dimensions_m.y(), 1000 * best->dimensions_m.z(), best->fill_rate,
                  100 * (best->volume_m3 / s.volume() - 1), best->quality_flags);
    }
    a.centroid_err_mm += 1000 * (best->g_obj_ccs - c).norm();
    a.top_err_mm += 1000 * (best->scs_in_ccs.position - sc.to_ccs(s.top_center_world())).norm();
    // Footprint dims and yaw (boxes / lying cylinders have a defined yaw).
    Eigen::Vector3d truth_dims = s.size;
    if (s.kind == vg_test::Shape::kStandingCylinder) truth_dims = {s.size.x(), s.size.y(), s.size.z()};
    Eigen::Vector3d est = best->dimensions_m;
    a.dims_err_mm += 1000 * (est - truth_dims).cwiseAbs().maxCoeff();
    if (s.kind != vg_test::Shape::kStandingCylinder) {
      const Eigen::Vector3d x_truth = sc.dir_to_ccs(Eigen::Vector3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0));
      const double cosang = std::abs(x_truth.dot(best->ocs_in_ccs.rotation.col(0)));
      a.yaw_err_deg += std::acos(std::min(1.0, cosang)) * 180 / M_PI;
    }
  }
  if (a.matched) {
    a.centroid_err_mm /= a.matched;
    a.top_err_mm /= a.matched;
    a.dims_err_mm /= a.matched;
    a.yaw_err_deg /= 2;  // two shapes with a yaw
  }
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 50;
  const vg_test::Scene sc = vg_test::three_object_scene(0.0015);
  const vp::Cloud cloud = vg_test::render(sc);
  std::printf("scene: 640x480 organized, 3 objects, camera %.2f m at %.0f deg elevation, axial noise %.4f z^2\n",
              sc.cam_distance_m, sc.cam_elevation_deg, sc.noise_sigma_at_1m);

  // ---- Ours (organized fast path).
  vp::PerceptionConfig cfg;
  std::vector<double> crop, table, cluster, estimate, total;
  vp::SceneEstimate last;
  for (int r = 0; r < reps + 3; ++r) {
    last = vp::perceive(cloud.view(), cfg);
    if (r < 3) continue;  // warm-up
    crop.push_back(last.timing.crop_ms + last.timing.downsample_ms);
    table.push_back(last.timing.table_ms);
    cluster.push_back(last.timing.cluster_ms);
    estimate.push_back(last.timing.estimate_ms);
    total.push_back(last.timing.total_ms);
  }
  const Accuracy ours = score(sc, last.objects);

  // ---- Classic PCL chain: segmentation (pcl_classic) + per cluster ProjectInliers, ConcaveHull, PCA.
  vp::PerceptionConfig classic_cfg;
  classic_cfg.segmenter.method = "pcl_classic";
  classic_cfg.estimator.footprint_method = "pca";
  classic_cfg.estimator.cylinder_refinement = false;
  std::vector<double> c_crop, c_voxel, c_table, c_cluster, c_hull, c_est, c_total;
  std::vector<vp::ObjectEstimate> classic_objs;
  const int classic_reps = std::max(1, reps / 5);
  for (int r = 0; r < classic_reps + 1; ++r) {
    const double t0 = now_ms();
    vp::StageTiming t;
    // segment() also maps clusters back to input indices for pcl_classic (scoring
    // only); the stage timings it reports exclude that.
    const vp::Segmentation seg = vp::segment(cloud.view(), classic_cfg.segmenter, &t);
    const double seg_ms = t.crop_ms + t.downsample_ms + t.table_ms + t.cluster_ms;
    const double t1 = now_ms();
    for (const vp::Cluster& cl : seg.clusters) {
      pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
      for (const auto& p : cl.points) pts->points.emplace_back(p.x(), p.y(), p.z());
      pts->width = static_cast<std::uint32_t>(pts->size());
      pts->height = 1;
      pcl::ModelCoefficients::Ptr coeff(new pcl::ModelCoefficients);
      coeff->values = {static_cast<float>(seg.table.normal.x()), static_cast<float>(seg.table.normal.y()),
                       static_cast<float>(seg.table.normal.z()), static_cast<float>(seg.table.d)};
      pcl::ProjectInliers<pcl::PointXYZ> proj;
      proj.setModelType(pcl::SACMODEL_PLANE);
      proj.setInputCloud(pts);
      proj.setModelCoefficients(coeff);
      pcl::PointCloud<pcl::PointXYZ>::Ptr flat(new pcl::PointCloud<pcl::PointXYZ>);
      proj.filter(*flat);
      pcl::ConcaveHull<pcl::PointXYZ> hull;
      hull.setInputCloud(flat);
      hull.setAlpha(0.01);
      pcl::PointCloud<pcl::PointXYZ> hull_pts;
      hull.reconstruct(hull_pts);
      Eigen::Vector4f centroid;
      pcl::compute3DCentroid(hull_pts, centroid);
      Eigen::Matrix3f cov;
      pcl::computeCovarianceMatrixNormalized(*flat, centroid, cov);
    }
    const double t2 = now_ms();
    std::vector<vp::ObjectEstimate> objs = vp::estimate_objects(seg, cloud.view(), classic_cfg.estimator);
    const double t3 = now_ms();
    (void)t1;
    if (r == 0) continue;  // warm-up
    c_crop.push_back(t.crop_ms);
    c_voxel.push_back(t.downsample_ms);
    c_table.push_back(t.table_ms);
    c_cluster.push_back(t.cluster_ms);
    c_hull.push_back(t2 - t1);
    c_est.push_back(t3 - t2);
    c_total.push_back(seg_ms + (t2 - t1) + (t3 - t2));
    classic_objs = std::move(objs);
    (void)t0;
  }
  const Accuracy classic = score(sc, classic_objs);

  std::printf("\nmedian ms over %d runs (ours) / %d runs (classic), one thread\n", reps, classic_reps);
  std::printf("%-34s %10s %10s\n", "stage", "ours", "classic");
  std::printf("%-34s %10.3f %10.3f\n", "crop (+ sub-grid for ours)", median(crop), median(c_crop));
  std::printf("%-34s %10s %10.3f\n", "voxel grid", "-", median(c_voxel));
  std::printf("%-34s %10.3f %10.3f\n", "table plane", median(table), median(c_table));
  std::printf("%-34s %10.3f %10.3f\n", "clusters", median(cluster), median(c_cluster));
  std::printf("%-34s %10s %10.3f\n", "concave hull + PCA (paper)", "-", median(c_hull));
  std::printf("%-34s %10.3f %10.3f\n", "object estimation", median(estimate), median(c_est));
  std::printf("%-34s %10.3f %10.3f\n", "TOTAL", median(total), median(c_total));
  std::printf("%-34s %10.3f %10.3f\n", "TOTAL, fastest run", *std::min_element(total.begin(), total.end()),
              *std::min_element(c_total.begin(), c_total.end()));
  std::printf("speed-up: %.1fx (medians), %.1fx (fastest runs)\n", median(c_total) / std::max(1e-9, median(total)),
              *std::min_element(c_total.begin(), c_total.end()) / std::max(1e-9, *std::min_element(total.begin(), total.end())));
  std::printf("\naccuracy (mean over matched objects)   ours      classic\n");
  std::printf("objects matched (of 3)          %8d  %8d\n", ours.matched, classic.matched);
  std::printf("centroid error, mm              %8.1f  %8.1f\n", ours.centroid_err_mm, classic.centroid_err_mm);
  std::printf("SCS origin vs top centre, mm    %8.1f  %8.1f\n", ours.top_err_mm, classic.top_err_mm);
  std::printf("worst MVOBB dimension error, mm %8.1f  %8.1f\n", ours.dims_err_mm, classic.dims_err_mm);
  std::printf("footprint axis error, deg       %8.1f  %8.1f\n", ours.yaw_err_deg, classic.yaw_err_deg);
  return 0;
}
