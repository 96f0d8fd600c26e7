// Clustering of the object points of an organized working grid (segment.cc's
// organized path): normals, crease barrier, union of image neighbours, seams,
// window closure, fragments. See organized_clusters.cc.
#pragma once

#include <cstdint>
#include <numeric>
#include <vector>

#include <Eigen/Core>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception::detail {

// Union-find over working-point indices. unite() keeps the smaller root, so a
// set's root does not depend on the order of path compression.
struct DisjointSets {
  std::vector<std::int32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The object points `obj` (working-grid indices, increasing) of the W x H grid
// `pts` (NaN where invalid), candidate[k] = index in obj of grid point k or -1.
// On return `sets` groups the object points into segments and veil[i] = 1 marks
// the points dropped (grazing-angle veil, isolated seam pixels).
void cluster_organized(int W, int H, const std::vector<Eigen::Vector3f>& pts, const std::vector<std::uint32_t>& obj,
                       const std::vector<std::int32_t>& candidate, const SegmenterConfig& config, DisjointSets& sets,
                       std::vector<unsigned char>& veil);

}  // namespace vacgrasp::perception::detail
