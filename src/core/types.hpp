// riverblock — small value types shared by all modules.
#pragma once

#include <array>
#include <cstdint>

namespace rb {

using Vec3 = std::array<double, 3>;  ///< a point or vector in m (or the unit of its quantity)
using Int3 = std::array<long, 3>;
using Index = std::int64_t;  ///< global ids of cells, nodes, elements

}  // namespace rb
