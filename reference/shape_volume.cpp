// The shape volume g = f - Laplacian(f) of the object-space cue (M6, M7), on the voxel grid.
#include "reference/detail.h"
#include "reference/reference_renderer.h"

#include <algorithm>

namespace keylight::reference {

std::vector<double> shapeVolume(const Volume& volume) {
    detail::checkVolume(volume);
    const glm::ivec3 n = volume.dims;
    std::vector<double> g(volume.voxelCount());
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) {
                // The 26-stencil ignores spacing, as the paper does (M6); borders clamp to edge.
                double neighbours = 0.0;
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            if (dx == 0 && dy == 0 && dz == 0)
                                continue;
                            neighbours += double(volume.at(std::clamp(x + dx, 0, n.x - 1),
                                                           std::clamp(y + dy, 0, n.y - 1),
                                                           std::clamp(z + dz, 0, n.z - 1)));
                        }
                g[volume.index(x, y, z)] = 27.0 * double(volume.at(x, y, z)) - neighbours;
            }
    return g;
}

} // namespace keylight::reference
