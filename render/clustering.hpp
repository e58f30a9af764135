// Average-linkage (UPGMA) clustering of ensemble members for the matrix plot and its dendrogram.
#pragma once

// Hierarchical clustering of ensemble members (average linkage, UPGMA) on a symmetric distance
// matrix: the order of the matrix plot's rows and columns and the dendrogram drawn beside it.

#include <cstddef>
#include <vector>

namespace surfdiff::render {

// Clusters are numbered like SciPy's linkage: 0..n−1 are the members, n + k the k-th merge.
struct Merge {
  int a = 0, b = 0;     // the two merged clusters, a < b
  double height = 0;    // their average-linkage distance
  int size = 0;         // members in the merged cluster
};

struct Dendrogram {
  std::size_t members = 0;
  std::vector<Merge> merges;      // n − 1 merges by increasing height (ties: lowest pair first)
  std::vector<int> leaf_order;    // members left to right (a before b at every merge)
};

// Average linkage: repeatedly merges the two closest clusters, the distance between clusters
// being the mean of all member-to-member distances. distances is n × n row-major, symmetric;
// only the upper triangle is read. Throws std::invalid_argument for a NaN or negative distance
// or a size that is not n × n.
Dendrogram average_linkage(const std::vector<double>& distances, std::size_t n);

}  // namespace surfdiff::render
