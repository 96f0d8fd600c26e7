// Scoring a segmentation against per-point labels (mOSD convention: 0 invalid,
// 1-9 table, 20-29 object 1, 30-39 object 2, ...; one decade = one object).
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "vacgrasp/perception/perception.hpp"

namespace vg_test {

// What counts as one segment of the truth. The data set (its README) labels
// each geometrically disjoint part of an object on its own (30, 31, ...) and
// groups an object's parts by decade (30-39 = object 3): kPart is the
// evaluation it defines for model-free segmentation (a part hidden behind an
// occluder cannot be joined to its other part without a model), kObject the
// one for model-based methods.
enum class Grouping { kObject, kPart };
inline int truth_segment(int label, Grouping grouping) { return grouping == Grouping::kObject ? label / 10 : label; }

struct SegmentationScore {
  int objects = 0;          // labelled objects in the scene
  int found = 0;            // objects whose best cluster has IoU >= 0.5 (and that cluster matches no other better)
  int false_clusters = 0;   // clusters with IoU < 0.5 against every object
  int clusters = 0;
  std::vector<double> best_iou;  // per object
};

inline SegmentationScore score_segmentation(const std::vector<int>& labels,
                                            const std::vector<std::vector<std::uint32_t>>& clusters,
                                            Grouping grouping = Grouping::kObject) {
  SegmentationScore s;
  std::map<int, std::set<std::uint32_t>> objects;
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 20) objects[truth_segment(labels[i], grouping)].insert(static_cast<std::uint32_t>(i));
  s.objects = static_cast<int>(objects.size());
  s.clusters = static_cast<int>(clusters.size());
  std::vector<std::vector<double>> iou(objects.size(), std::vector<double>(clusters.size(), 0.0));
  int oi = 0;
  for (const auto& [id, pix] : objects) {
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      std::size_t inter = 0;
      for (std::uint32_t i : clusters[c]) inter += pix.count(i);
      const double uni = static_cast<double>(pix.size() + clusters[c].size() - inter);
      iou[oi][c] = uni > 0 ? inter / uni : 0.0;
    }
    ++oi;
  }
  // IoU >= 0.5 makes the match one-to-one by construction.
  for (std::size_t o = 0; o < objects.size(); ++o) {
    double best = 0;
    for (std::size_t c = 0; c < clusters.size(); ++c) best = std::max(best, iou[o][c]);
    s.best_iou.push_back(best);
    if (best >= 0.5) ++s.found;
  }
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    double best = 0;
    for (std::size_t o = 0; o < objects.size(); ++o) best = std::max(best, iou[o][c]);
    if (best < 0.5) ++s.false_clusters;
  }
  return s;
}

// The same for a segmentation's clusters (their point indices).
inline SegmentationScore score_segmentation(const std::vector<int>& labels, const vacgrasp::perception::Segmentation& seg,
                                            Grouping grouping = Grouping::kObject) {
  std::vector<std::vector<std::uint32_t>> clusters;
  clusters.reserve(seg.clusters.size());
  for (const auto& c : seg.clusters) clusters.push_back(c.indices);
  return score_segmentation(labels, clusters, grouping);
}

// The table plane fitted (least squares) to the table-labelled points (labels
// 1-9), oriented towards the camera at the CCS origin, with two in-plane axes.
struct LabelledTable {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // towards the camera
  double d = 0;
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  // in-plane axes
  double height(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
  Eigen::Vector2d in_plane(const Eigen::Vector3d& p) const { return {u.dot(p), v.dot(p)}; }
};

inline bool fit_labelled_table(const vacgrasp::perception::Cloud& cloud, const std::vector<int>& labels, LabelledTable& out) {
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 1 || labels[i] > 9) continue;
    const Eigen::Vector3d p = cloud.view().point(i).cast<double>();
    if (p.allFinite()) pts.push_back(p);
  }
  if (pts.size() < 100) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - c) * (p - c).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  if (n.dot(-c) < 0) n = -n;  // the camera is at the CCS origin, above the table
  out.normal = n;
  out.d = -n.dot(c);
  out.u = es.eigenvectors().col(2);
  out.v = n.cross(out.u);
  return true;
}

}  // namespace vg_test
