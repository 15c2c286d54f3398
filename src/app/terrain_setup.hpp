// riverblock — the case's terrain list (core/case.hpp TerrainConfig) turned into one fixed
// triangle mesh: generators of lagrange/terrain.hpp, files through io/terrain_files.hpp; each
// entry translated, the entries appended with their index × 100 added to the surface ids.
#pragma once

#include "core/case.hpp"
#include "lagrange/terrain.hpp"

namespace rb {

/// Which entries: all of them (the blocks' contact surface), or those with `water_solid` (the
/// Euler grid's static solid).
enum class TerrainUse { contact, water_solid };

/// Throws rb::InputError naming the case file and the entry (terrain[i].<key>) on a bad value.
/// The surface ids are index × 100 + the generator's part whichever entries are taken.
lagrange::TerrainMesh build_terrain(const CaseConfig& cfg, TerrainUse use = TerrainUse::contact);

/// Whether any entry is part of the Euler grid's static solid.
bool has_water_solid(const CaseConfig& cfg);

}  // namespace rb
