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

#include "coupling/contact.hpp"
#include "lagrange/cohesive.hpp"

namespace rb::coupling {

/// Exclude every block pair `cohesive` still joins from `contact`, and hand each back to it when
/// the cohesive module releases it. Call after constructing both and before the run (or restart).
inline void link_cohesive_contact(lagrange::Cohesive& cohesive, const std::shared_ptr<Contact>& contact) {
  std::vector<std::pair<std::int32_t, std::int32_t>> bonded;
  for (std::size_t q = 0; q < cohesive.block_pairs().size(); ++q)
    if (!cohesive.released(q)) bonded.push_back(cohesive.block_pairs()[q]);
  std::sort(bonded.begin(), bonded.end());  // sorted inserts append: O(n) in all
  for (const auto& [a, b] : bonded) contact->exclude_block_pair(a, b);
  cohesive.set_release_hook([contact](std::int32_t a, std::int32_t b) { contact->include_block_pair(a, b); });
}

}  // namespace rb::coupling
