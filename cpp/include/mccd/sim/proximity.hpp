#pragma once
/// Smallest UAV-UAV distances within and across clusters in O(N) per call: a uniform grid (cell
/// list) over x-y with cell size = cutoff. A pair closer than the cutoff in 3-D is closer in x-y,
/// hence in the same or an adjacent cell, so every distance below the cutoff is found; larger ones
/// are reported as the cutoff. The grid is dense over the points' bounding box when that has at
/// most 16 N + 64 cells (each pair is then examined once, from a half shell of neighbour cells), and
/// hashed otherwise, so that memory never depends on the airspace.
#include <cstdint>
#include <vector>

namespace mccd {

/// Reusable cell list for a fixed number of points.
class ProximityGrid {
 public:
  /// `num_points` points, search radius `cutoff` (m, > 0). Throws InvalidInputError otherwise.
  ProximityGrid(int num_points, double cutoff);

  /// Search radius and cell size (m).
  double cutoff() const { return cutoff_; }

  /// For points (x, y, z: num_points each) with cluster ids in [0, num_clusters): per cluster the
  /// smallest distance between two of its points (`within`) and from one of its points to a point
  /// of another cluster (`across`), each min(distance, cutoff). Outputs have num_clusters entries.
  /// Allocation-free; coordinates must be finite (not checked).
  void min_distances(const double* x, const double* y, const double* z, const int* cluster, int num_clusters,
                     double* within, double* across);

 private:
  std::uint32_t hash_bucket(std::int64_t cx, std::int64_t cy) const;
  // Counting sort of the points by cell (bucket_of_ must be filled); fills start_ and the s* arrays.
  void sort_points(const double* x, const double* y, const double* z, const int* cluster, std::size_t buckets);
  // Distances of sorted entry a to sorted entries [begin, end).
  void scan(int a, int begin, int end, double* within, double* across) const;

  int n_ = 0;
  double cutoff_ = 0;
  double inv_cell_ = 0;
  std::uint32_t hash_mask_ = 0;
  std::vector<int> start_;  // bucket b holds sorted entries start_[b] .. start_[b+1]-1
  std::vector<std::uint32_t> bucket_of_;
  std::vector<std::int64_t> cell_x_, cell_y_;
  std::vector<double> sx_, sy_, sz_;  // coordinates in bucket order
  std::vector<int> scluster_;
  std::vector<std::int64_t> scell_x_, scell_y_;
};

}  // namespace mccd
