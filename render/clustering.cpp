#include "render/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surfdiff::render {

Dendrogram average_linkage(const std::vector<double>& distances, std::size_t n) {
  if (distances.size() != n * n) throw std::invalid_argument("average_linkage: distance matrix is not n x n");
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (!(distances[i * n + j] >= 0)) throw std::invalid_argument("average_linkage: NaN or negative distance");
  Dendrogram tree;
  tree.members = n;
  if (n == 0) return tree;

  // Working copy over slots 0..n−1; a merged cluster takes its lower slot.
  std::vector<double> d(distances);
  std::vector<int> id(n), size(n, 1);
  std::vector<bool> active(n, true);
  for (std::size_t i = 0; i < n; ++i) id[i] = int(i);
  std::vector<int> left(n - 1), right(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!active[i]) continue;
      for (std::size_t j = i + 1; j < n; ++j)
        if (active[j] && d[i * n + j] < best) best = d[i * n + j], bi = i, bj = j;
    }
    const int a = std::min(id[bi], id[bj]), b = std::max(id[bi], id[bj]);
    const int merged = size[bi] + size[bj];
    tree.merges.push_back({a, b, best, merged});
    left[k] = a, right[k] = b;
    for (std::size_t m = 0; m < n; ++m) {
      if (!active[m] || m == bi || m == bj) continue;
      const double dm = (size[bi] * d[std::min(bi, m) * n + std::max(bi, m)] +
                         size[bj] * d[std::min(bj, m) * n + std::max(bj, m)]) / merged;
      d[std::min(bi, m) * n + std::max(bi, m)] = dm;
    }
    active[bj] = false;
    size[bi] = merged;
    id[bi] = int(n + k);
  }

  // Leaves left to right: depth-first from the root, a before b.
  std::vector<int> stack{n > 1 ? int(2 * n - 2) : 0};
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    if (c < int(n)) {
      tree.leaf_order.push_back(c);
    } else {
      stack.push_back(right[std::size_t(c) - n]);
      stack.push_back(left[std::size_t(c) - n]);
    }
  }
  return tree;
}

}  // namespace surfdiff::render
