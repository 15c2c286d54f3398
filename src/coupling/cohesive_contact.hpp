// riverblock — the hand-over from cohesive interfaces to contact (DESIGN.md §2.3, §2.4;
// docs/cohesive.md). While a block pair is joined by a cohesive interface the interface carries
// every force between its faces (tension, shear, compression), and contact must not push the
// same faces again; once the interface has failed and its faces have opened (or slid), contact
// takes over with Coulomb friction. This couples the two modules without either knowing the
// other: contact skips the excluded pairs, the cohesive module calls the hook once per release.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "core/union_find.hpp"
#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"

namespace rb::coupling {

/// The edge and corner neighbours of bonded bodies, and which of them a release hands back.
///
/// A touching pair (a, b) is a Verlet pair of x(0) within one bonded body (blocks joined by
/// interfaces, directly or through others) that no interface joins: lattice neighbours that touch
/// at an edge or a corner. While every interface of the blocks bonded to a or b is intact, a and b
/// are held to each other through their common neighbours (an edge pair: a–c–b; a corner pair:
/// a–c–d–b with c bonded to a and d to b), so their relative motion is the interfaces' elastic
/// strain (µm) and contact there carries no force. A release of interface (p, q) therefore hands
/// back the touching pairs with a block in N(p) ∪ N(q), where N(x) is x and the blocks joined to x
/// by interfaces (released or not): every path of an edge or corner pair runs through that set.
/// (Until session 11 a body's first release handed back all of its pairs at once: 150 000 contact
/// points for 26 broken interfaces in the k = 19 source rock, a step 4× smaller, docs/contact.md.)
class TouchingPairs {
 public:
  using Pair = std::pair<std::int32_t, std::int32_t>;
  /// joined: the block pairs of the interfaces; verlet: the contact pairs of x(0).
  TouchingPairs(const std::vector<Pair>& joined, const std::vector<Pair>& verlet) {
    std::int32_t nb = 0;
    for (const auto& [a, b] : joined) nb = std::max({nb, a + 1, b + 1});
    UnionFind bodies(static_cast<std::size_t>(nb));
    for (const auto& [a, b] : joined) bodies.unite(a, b);
    bonded_.resize(std::size_t(nb));
    for (const auto& [a, b] : joined) bonded_[std::size_t(a)].push_back(b), bonded_[std::size_t(b)].push_back(a);
    std::vector<Pair> all(joined.begin(), joined.end());
    for (auto& [a, b] : all)
      if (a > b) std::swap(a, b);
    std::sort(all.begin(), all.end());
    for (auto [a, b] : verlet) {
      if (a > b) std::swap(a, b);
      if (a == b || b >= nb || bodies.find(a) != bodies.find(b) || std::binary_search(all.begin(), all.end(), Pair{a, b}))
        continue;
      pairs_.push_back({a, b});
    }
    std::sort(pairs_.begin(), pairs_.end());
    pairs_.erase(std::unique(pairs_.begin(), pairs_.end()), pairs_.end());
    of_block_.resize(std::size_t(nb));
    for (std::size_t t = 0; t < pairs_.size(); ++t) {
      of_block_[std::size_t(pairs_[t].first)].push_back(std::uint32_t(t));
      of_block_[std::size_t(pairs_[t].second)].push_back(std::uint32_t(t));
    }
    handed_.assign(pairs_.size(), 0);
  }
  const std::vector<Pair>& pairs() const { return pairs_; }
  bool handed_back(std::size_t t) const { return handed_[t] != 0; }
  /// The touching pairs the release of interface (p, q) hands back (each once over the run).
  std::vector<Pair> release(std::int32_t p, std::int32_t q) {
    std::vector<Pair> out;
    const auto visit = [&](std::int32_t x) {
      if (x < 0 || std::size_t(x) >= of_block_.size()) return;
      for (const std::uint32_t t : of_block_[std::size_t(x)])
        if (!handed_[t]) handed_[t] = 1, out.push_back(pairs_[t]);
    };
    for (const std::int32_t e : {p, q}) {
      visit(e);
      if (e >= 0 && std::size_t(e) < bonded_.size())
        for (const std::int32_t n : bonded_[std::size_t(e)]) visit(n);
    }
    return out;
  }

 private:
  std::vector<Pair> pairs_;
  std::vector<std::vector<std::uint32_t>> of_block_;   // per block: its touching pairs
  std::vector<std::vector<std::int32_t>> bonded_;      // per block: the blocks joined to it
  std::vector<std::uint8_t> handed_;
};

/// Exclude every block pair `cohesive` still joins from `contact`, and hand each back to it when
/// the cohesive module releases it. Call after constructing both and before the run (or restart).
/// Also excluded: the touching pairs of each bonded body (TouchingPairs), each handed back when an
/// interface next to it is released. Inside an intact body the interfaces carry every force
/// between its blocks and these contacts carry none (their "penetration" is the elastic strain at
/// a shared edge, µm), yet in the bonded source rock they were most of the contact work: the
/// 1000-block k = 9 source rock evaluated ≈ 8000 such pairs every step of its 7.6 s slide
/// (docs/cohesive.md).
inline void link_cohesive_contact(lagrange::Cohesive& cohesive, const std::shared_ptr<Contact>& contact) {
  const auto& joined = cohesive.block_pairs();
  std::vector<std::pair<std::int32_t, std::int32_t>> bonded;
  for (std::size_t q = 0; q < joined.size(); ++q)
    if (!cohesive.released(q)) bonded.push_back(joined[q]);
  contact->exclude_block_pairs(bonded);

  auto touching = std::make_shared<TouchingPairs>(joined, contact->block_pairs());
  // A restart: the pairs next to interfaces released before it are contact's already.
  for (std::size_t q = 0; q < joined.size(); ++q)
    if (cohesive.released(q)) touching->release(joined[q].first, joined[q].second);
  std::vector<std::pair<std::int32_t, std::int32_t>> excluded;
  for (std::size_t t = 0; t < touching->pairs().size(); ++t)
    if (!touching->handed_back(t)) excluded.push_back(touching->pairs()[t]);
  contact->exclude_block_pairs(excluded);
  cohesive.set_release_hook([contact, touching](std::int32_t a, std::int32_t b) {
    contact->include_block_pair(a, b);
    const auto back = touching->release(a, b);
    if (!back.empty()) contact->include_block_pairs(back);
  });
}

}  // namespace rb::coupling
