#include "host/empty_space.h"

#include <algorithm>
#include <cmath>

namespace keylight {

namespace {

// Chebyshev (chessboard) distance to the nearest visible brick, capped at 255: two raster
// sweeps over the 26 neighbours with unit steps (the metric is the length of a shortest path of
// such steps; empty_space_test.cpp checks it by brute force). Outside the grid nothing is
// visible, so no neighbour there is ever nearer.
std::vector<std::uint8_t> chebyshevDistance(const std::vector<std::uint8_t>& visible,
                                            glm::ivec3 d) {
    std::vector<std::uint8_t> dist(visible.size());
    for (std::size_t i = 0; i < visible.size(); ++i)
        dist[i] = visible[i] != 0 ? 0 : 255;
    const auto at = [&](int x, int y, int z) { return (std::size_t(z) * d.y + y) * d.x + x; };
    const auto relax = [&](int x, int y, int z, int sign) {
        std::uint8_t& here = dist[at(x, y, z)];
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    // The 13 neighbours earlier in this sweep's raster order.
                    const int order = (dz * 3 + dy) * 3 + dx;
                    if (order * sign >= 0)
                        continue;
                    const int nx = x + dx, ny = y + dy, nz = z + dz;
                    if (nx < 0 || ny < 0 || nz < 0 || nx >= d.x || ny >= d.y || nz >= d.z)
                        continue;
                    here = std::uint8_t(std::min(int(here), dist[at(nx, ny, nz)] + 1));
                }
    };
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x)
                relax(x, y, z, 1);
    for (int z = d.z - 1; z >= 0; --z)
        for (int y = d.y - 1; y >= 0; --y)
            for (int x = d.x - 1; x >= 0; --x)
                relax(x, y, z, -1);
    return dist;
}

} // namespace

MinMaxGrid buildMinMaxGrid(const Volume& v) {
    MinMaxGrid grid;
    grid.dims = (v.dims + kBrickEdge - 1) / kBrickEdge;
    grid.minMax.assign(std::size_t(grid.dims.x) * grid.dims.y * grid.dims.z,
                       glm::vec2(1e30f, -1e30f));
    // Per voxel, fold into every brick whose apron contains it (at most 2 per axis).
    for (int z = 0; z < v.dims.z; ++z) {
        const int bz0 = std::max(0, (z - 1) / kBrickEdge),
                  bz1 = std::min(grid.dims.z - 1, (z + 1) / kBrickEdge);
        for (int y = 0; y < v.dims.y; ++y) {
            const int by0 = std::max(0, (y - 1) / kBrickEdge),
                      by1 = std::min(grid.dims.y - 1, (y + 1) / kBrickEdge);
            const float* row = &v.f[v.index(0, y, z)];
            for (int bx = 0; bx < grid.dims.x; ++bx) {
                const int x0 = std::max(0, bx * kBrickEdge - 1);
                const int x1 = std::min(v.dims.x, (bx + 1) * kBrickEdge + 1);
                float lo = 1e30f, hi = -1e30f;
                for (int x = x0; x < x1; ++x) {
                    lo = std::min(lo, row[x]);
                    hi = std::max(hi, row[x]);
                }
                for (int bz = bz0; bz <= bz1; ++bz)
                    for (int by = by0; by <= by1; ++by) {
                        glm::vec2& mm =
                            grid.minMax[(std::size_t(bz) * grid.dims.y + by) * grid.dims.x + bx];
                        mm.x = std::min(mm.x, lo);
                        mm.y = std::max(mm.y, hi);
                    }
            }
        }
    }
    return grid;
}

Occupancy classify(const MinMaxGrid& grid, const std::vector<glm::vec4>& table,
                   glm::ivec3 volumeDims) {
    const int n = int(table.size());
    // nonzero[i]: count of entries < i with alpha > 0, so a range test is O(1).
    std::vector<int> nonzero(n + 1, 0);
    for (int i = 0; i < n; ++i)
        nonzero[i + 1] = nonzero[i] + (table[i].w > 0.0f ? 1 : 0);
    Occupancy occ;
    occ.dims = grid.dims;
    occ.visible.assign(grid.minMax.size(), 0);
    occ.voxelLo = volumeDims;
    occ.voxelHi = glm::ivec3(0);
    for (int bz = 0; bz < grid.dims.z; ++bz)
        for (int by = 0; by < grid.dims.y; ++by)
            for (int bx = 0; bx < grid.dims.x; ++bx) {
                const std::size_t i = (std::size_t(bz) * grid.dims.y + by) * grid.dims.x + bx;
                const glm::vec2 mm = grid.minMax[i];
                // Entries the lookup can touch for f in [min, max], one wider each side for the
                // kernel's float rounding of the interpolated f.
                const double x0 = std::clamp(double(mm.x), 0.0, 1.0) * (n - 1);
                const double x1 = std::clamp(double(mm.y), 0.0, 1.0) * (n - 1);
                const int lo = std::max(0, int(std::floor(x0)) - 1);
                const int hi = std::min(n - 1, int(std::floor(x1)) + 2);
                if (nonzero[hi + 1] - nonzero[lo] == 0)
                    continue;
                occ.visible[i] = 1;
                occ.any = true;
                const glm::ivec3 b(bx, by, bz);
                occ.voxelLo = glm::min(occ.voxelLo, b * kBrickEdge);
                occ.voxelHi = glm::max(occ.voxelHi, glm::min((b + 1) * kBrickEdge, volumeDims));
            }
    occ.leap = chebyshevDistance(occ.visible, occ.dims);
    return occ;
}

std::vector<std::uint8_t> deviceOccupancy(const Occupancy& occ) {
    std::vector<std::uint8_t> bytes = occ.visible;
    bytes.insert(bytes.end(), occ.leap.begin(), occ.leap.end());
    return bytes;
}

} // namespace keylight
