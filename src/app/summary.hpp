// riverblock — the case summary printed by `riverblock check` and at the start of a run.
#pragma once

#include <string>
#include <vector>

#include "core/case.hpp"

namespace rb {

/// Lines: grid size, water, blocks/nodes/elements/interfaces, estimated stable step, memory.
std::vector<std::string> case_summary_lines(const CaseConfig& cfg);

}  // namespace rb
