// riverblock — the hand-over from cohesive interfaces to contact (DESIGN.md §2.3, §2.4;
// docs/cohesive.md). While a block pair is joined by a cohesive interface the interface carries
// every force between its faces (tension, shear, compression), and contact must not push the
// same faces again; once the interface has failed and its faces have opened (or slid), contact
// takes over with Coulomb friction. This couples the two modules without either knowing the
// other: contact skips the excluded pairs, the cohesive module calls the hook once per release.
#pragma once

#include <algorithm>
#include <memory>
#include <utility>
#include <vector>

#include "core/union_find.hpp"
#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"

namespace rb::coupling {

/// Exclude every block pair `cohesive` still joins from `contact`, and hand each back to it when
/// the cohesive module releases it. Call after constructing both and before the run (or restart).
///
/// Also excluded, while their bonded body is whole: the pairs of one body (blocks joined by
/// interfaces, directly or through others) that no interface joins — lattice neighbours that touch
/// at an edge or a corner. Inside an intact body the interfaces carry every force between its
/// blocks and these contacts carry none (their "penetration" is the elastic strain at a shared
/// edge, µm), yet in the bonded source rock they were most of the contact work: the 1000-block
/// k = 9 source rock evaluated ≈ 8000 such pairs every step of its 7.6 s slide (docs/cohesive.md).
/// At the body's first release all of them return to contact, before the step that follows it.
inline void link_cohesive_contact(lagrange::Cohesive& cohesive, const std::shared_ptr<Contact>& contact) {
  const auto& joined = cohesive.block_pairs();
  std::vector<std::pair<std::int32_t, std::int32_t>> bonded;
  for (std::size_t q = 0; q < joined.size(); ++q)
    if (!cohesive.released(q)) bonded.push_back(joined[q]);
  contact->exclude_block_pairs(bonded);

  // Bodies: the blocks joined by interfaces, released or not.
  struct Bodies {
    UnionFind sets;
    std::vector<std::uint8_t> broken;                                          // per body root
    std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> touching;  // per body root
    std::size_t find(std::int32_t b) { return std::size_t(sets.find(b)); }
  };
  auto bodies = std::make_shared<Bodies>();
  std::int32_t nb = 0;
  for (const auto& [a, b] : joined) nb = std::max({nb, a + 1, b + 1});
  bodies->sets = UnionFind(std::size_t(nb));
  for (const auto& [a, b] : joined) bodies->sets.unite(a, b);
  bodies->broken.assign(std::size_t(nb), 0);
  bodies->touching.resize(std::size_t(nb));
  for (std::size_t q = 0; q < joined.size(); ++q)
    if (cohesive.released(q)) bodies->broken[bodies->find(joined[q].first)] = 1;
  std::vector<std::pair<std::int32_t, std::int32_t>> all(joined.begin(), joined.end());
  for (auto& [a, b] : all)
    if (a > b) std::swap(a, b);
  std::sort(all.begin(), all.end());
  std::vector<std::pair<std::int32_t, std::int32_t>> excluded;
  for (auto [a, b] : contact->block_pairs()) {  // the Verlet pairs of x(0)
    if (a > b) std::swap(a, b);
    if (b >= nb || bodies->find(a) != bodies->find(b) || std::binary_search(all.begin(), all.end(), std::pair{a, b}))
      continue;
    const std::size_t r = bodies->find(a);
    bodies->touching[r].push_back({a, b});
    if (!bodies->broken[r]) excluded.push_back({a, b});
  }
  contact->exclude_block_pairs(excluded);
  cohesive.set_release_hook([contact, bodies](std::int32_t a, std::int32_t b) {
    contact->include_block_pair(a, b);
    const std::size_t r = bodies->find(a);
    if (bodies->broken[r]) return;
    bodies->broken[r] = 1;
    contact->include_block_pairs(bodies->touching[r]);
  });
}

}  // namespace rb::coupling
