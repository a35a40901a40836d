#pragma once
// Empty-space skipping (issue 5): a min-max grid over bricks of the volume (once per volume),
// classified against the transfer function (once per transfer function) into visible and empty
// bricks. Conservative: a brick is empty only if every sample whose trilinear footprint can touch
// it is exactly transparent, so skipping it changes no pixel.
#include "common/volume.h"

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace keylight {

constexpr int kBrickEdge = 4; ///< voxels per brick edge

/// Min and max of f over each brick plus a one-voxel apron (the trilinear footprint).
struct MinMaxGrid {
    glm::ivec3 dims{0}; ///< bricks per axis, ceil(n / kBrickEdge)
    std::vector<glm::vec2> minMax;
};
MinMaxGrid buildMinMaxGrid(const Volume& volume);

struct Occupancy {
    glm::ivec3 dims{0};
    std::vector<std::uint8_t> visible; ///< 1 per brick that may be non-transparent
    /// Per brick, 0 where visible, else its Chebyshev distance in bricks to the nearest visible
    /// brick (bricks outside the grid count as empty), at most 255: every brick less than that
    /// far is empty, so a ray can leap out of the whole cube of them at once.
    std::vector<std::uint8_t> leap;
    glm::ivec3 voxelLo{0}, voxelHi{0}; ///< tight voxel bounds [lo, hi) of the visible bricks
    bool any = false;
};
/// Classifies bricks against a transfer table (M4 interpolation: entries floor(x) and floor(x)+1).
Occupancy classify(const MinMaxGrid& grid, const std::vector<glm::vec4>& table,
                   glm::ivec3 volumeDims);

/// The device's occupancy grid: visible, then leap (kernels/light_sweep.cl reads the first,
/// kernels/raycast.cl the second), one upload.
constexpr int kOccupancyBytesPerBrick = 2;
std::vector<std::uint8_t> deviceOccupancy(const Occupancy& occupancy);

} // namespace keylight
