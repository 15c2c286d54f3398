// riverblock — the case's terrain list (core/case.hpp TerrainConfig) turned into one fixed
// triangle mesh: generators of lagrange/terrain.hpp, files through io/terrain_files.hpp; each
// entry translated, the entries appended with their index × 100 added to the surface ids.
#pragma once

#include "core/case.hpp"
#include "lagrange/terrain.hpp"

namespace rb {

/// Throws rb::InputError naming the case file and the entry (terrain[i].<key>) on a bad value.
lagrange::TerrainMesh build_terrain(const CaseConfig& cfg);

}  // namespace rb
