// riverblock — disjoint sets over 0 … n−1 (union by the smaller root, path halving). Used for the
// connected pieces of the welded terrain (coupling/contact.cpp) and the bonded bodies of blocks
// (coupling/cohesive_contact.hpp).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rb {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n = 0) : root_(n) {
    for (std::size_t q = 0; q < n; ++q) root_[q] = std::int64_t(q);
  }
  /// The set's representative: its smallest member.
  std::int64_t find(std::int64_t q) {
    while (root_[std::size_t(q)] != q) q = root_[std::size_t(q)] = root_[std::size_t(root_[std::size_t(q)])];
    return q;
  }
  void unite(std::int64_t a, std::int64_t b) {
    const std::int64_t ra = find(a), rb = find(b);
    if (ra != rb) root_[std::size_t(std::max(ra, rb))] = std::min(ra, rb);
  }

 private:
  std::vector<std::int64_t> root_;
};

}  // namespace rb
