// The paper's classic PCL chain, kept for comparison (method: pcl_classic):
// PassThrough x/y/z, VoxelGrid, SACSegmentation (plane, most inliers),
// ExtractIndices, EuclideanClusterExtraction.
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "internal.hpp"

namespace vacgrasp::perception::detail {

Segmentation segment_pcl_classic(const CloudView& cloud, const SegmenterConfig& c, StageTiming* timing) {
  Segmentation seg;
  StageTiming local;
  StageTiming& t = timing ? *timing : local;
  Stopwatch sw;
  using PointT = pcl::PointXYZ;
  pcl::PointCloud<PointT>::Ptr raw(new pcl::PointCloud<PointT>);
  const std::size_t n = cloud.size();
  if (n == 0 || cloud.xyz == nullptr) {
    seg.status = "empty cloud: no points";
    return seg;
  }
  const std::size_t stride = std::max<std::size_t>(1, (n + c.max_input_points - 1) / c.max_input_points);
  raw->points.reserve(n / stride);
  for (std::size_t i = 0; i < n; i += stride) raw->points.emplace_back(cloud.xyz[3 * i], cloud.xyz[3 * i + 1], cloud.xyz[3 * i + 2]);
  raw->width = static_cast<std::uint32_t>(raw->points.size());
  raw->height = 1;
  raw->is_dense = false;

  pcl::PointCloud<PointT>::Ptr a(new pcl::PointCloud<PointT>), b(new pcl::PointCloud<PointT>);
  pcl::PassThrough<PointT> pass;
  pass.setInputCloud(raw);
  pass.setFilterFieldName("z");
  pass.setFilterLimits(static_cast<float>(c.crop_min_m.z()), static_cast<float>(c.crop_max_m.z()));
  pass.filter(*a);
  pass.setInputCloud(a);
  pass.setFilterFieldName("x");
  pass.setFilterLimits(static_cast<float>(c.crop_min_m.x()), static_cast<float>(c.crop_max_m.x()));
  pass.filter(*b);
  pass.setInputCloud(b);
  pass.setFilterFieldName("y");
  pass.setFilterLimits(static_cast<float>(c.crop_min_m.y()), static_cast<float>(c.crop_max_m.y()));
  pass.filter(*a);
  t.crop_ms = sw.lap_ms();
  seg.valid_points = a->size();
  if (a->size() < 3) {
    seg.status = "no valid point inside the workspace crop";
    return seg;
  }

  pcl::VoxelGrid<PointT> voxel;
  voxel.setInputCloud(a);
  const float leaf = static_cast<float>(c.leaf_size_m);
  voxel.setLeafSize(leaf, leaf, leaf);
  voxel.filter(*b);
  t.downsample_ms = sw.lap_ms();

  pcl::SACSegmentation<PointT> sac;
  sac.setOptimizeCoefficients(true);
  sac.setModelType(pcl::SACMODEL_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(c.ransac_distance_m);
  sac.setMaxIterations(c.ransac_iterations);
  sac.setInputCloud(b);
  pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
  pcl::ModelCoefficients coeff;
  sac.segment(*inliers, coeff);
  if (inliers->indices.size() < 3 || coeff.values.size() != 4) {
    seg.status = "no table found: RANSAC found no plane";
    t.table_ms = sw.lap_ms();
    return seg;
  }
  Plane plane;
  plane.normal = Eigen::Vector3d(coeff.values[0], coeff.values[1], coeff.values[2]);
  const double len = plane.normal.norm();
  plane.normal /= len;
  plane.d = coeff.values[3] / len;
  orient_towards_camera(plane);
  seg.table_found = true;
  seg.table = plane;
  seg.table_inliers = inliers->indices.size();
  pcl::ExtractIndices<PointT> extract;
  extract.setInputCloud(b);
  extract.setIndices(inliers);
  extract.setNegative(true);
  pcl::PointCloud<PointT>::Ptr objects(new pcl::PointCloud<PointT>);
  extract.filter(*objects);
  // The paper keeps every outlier; points below the table cannot be objects on it.
  pcl::PointCloud<PointT>::Ptr above(new pcl::PointCloud<PointT>);
  for (const auto& p : objects->points) {
    const double h = plane.distance(Eigen::Vector3d(p.x, p.y, p.z));
    if (h >= c.min_object_height_m && h <= c.max_object_height_m) above->points.push_back(p);
  }
  above->width = static_cast<std::uint32_t>(above->points.size());
  above->height = 1;
  t.table_ms = sw.lap_ms();
  if (above->empty()) {
    seg.status = "nothing on the table";
    return seg;
  }

  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  tree->setInputCloud(above);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<PointT> ec;
  ec.setClusterTolerance(c.cluster_tolerance_m);
  ec.setMinClusterSize(c.cluster_min_points);
  ec.setMaxClusterSize(c.cluster_max_points);
  ec.setSearchMethod(tree);
  ec.setInputCloud(above);
  ec.extract(clusters);
  for (const auto& ci : clusters) {
    Cluster cl;
    for (int i : ci.indices) {
      const auto& p = above->points[i];
      cl.points.emplace_back(p.x, p.y, p.z);
      for (int k = 0; k < 3; ++k) {
        const double v = k == 0 ? p.x : (k == 1 ? p.y : p.z);
        if (v - c.crop_min_m[k] < c.leaf_size_m || c.crop_max_m[k] - v < c.leaf_size_m) cl.touches_border = true;
      }
    }
    seg.clusters.push_back(std::move(cl));
  }
  t.cluster_ms = sw.lap_ms();
  if (seg.clusters.empty()) seg.status = "nothing on the table (no cluster of at least cluster_min_points points)";
  return seg;
}

// Input indices for pcl_classic clusters (not timed: only scoring needs them):
// each input point joins the cluster of its nearest clustered point within the leaf.
void assign_input_indices(const CloudView& cloud, const SegmenterConfig& c, Segmentation& seg) {
  using PointT = pcl::PointXYZ;
  pcl::PointCloud<PointT>::Ptr all(new pcl::PointCloud<PointT>);
  std::vector<int> label;
  for (std::size_t k = 0; k < seg.clusters.size(); ++k)
    for (const auto& p : seg.clusters[k].points) {
      all->points.emplace_back(p.x(), p.y(), p.z());
      label.push_back(static_cast<int>(k));
    }
  if (all->empty()) return;
  all->width = static_cast<std::uint32_t>(all->size());
  all->height = 1;
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(all);
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const float r2 = static_cast<float>(c.leaf_size_m * c.leaf_size_m * 3.0);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const float* p = cloud.xyz + 3 * i;
    if (!finite3(p)) continue;
    const double h = seg.table.distance(Eigen::Vector3d(p[0], p[1], p[2]));
    if (h < c.min_object_height_m || h > c.max_object_height_m) continue;
    if (tree.nearestKSearch(PointT(p[0], p[1], p[2]), 1, idx, d2) == 1 && d2[0] <= r2)
      seg.clusters[label[idx[0]]].indices.push_back(static_cast<std::uint32_t>(i));
  }
}

}  // namespace vacgrasp::perception::detail
