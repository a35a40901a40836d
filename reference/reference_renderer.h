#pragma once
// The independent reference renderer (METHOD.md E1, E2): plain scalar C++ in double precision,
// following docs/model.md. It shares nothing with kernels/ or host/ beyond common/.
#include "common/image.h"
#include "common/params.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "reference/transfer_function.h"

#include <glm/glm.hpp>
#include <vector>

namespace keylight::reference {

/// g = 27 f - sum of the 26 neighbours, clamp-to-edge (M6, M7); x fastest.
std::vector<double> shapeVolume(const Volume& volume);

/// Key light arriving at each light-grid cell centre (M10-M15).
struct LightVolume {
    glm::ivec3 dims{0};
    std::vector<glm::dvec3> L; ///< x fastest
};

/// Builds the light volume by the scattering sweep (M13) or the RDRS10 split (M15), with the
/// reference's own evaluation of the transfer function at the volume's window
/// (reference/transfer_function.h).
LightVolume lightVolume(const Volume& volume, const TransferFunction& tf, const KeyLight& keyLight,
                        const LightVolumeParams& params, Propagation propagation, int threads = 0);
/// The same with a table of entries given by hand (tests of the sweep itself).
LightVolume lightVolume(const Volume& volume, const std::vector<glm::vec4>& tfTable,
                        const KeyLight& keyLight, const LightVolumeParams& params,
                        Propagation propagation, int threads = 0);
LightVolume lightVolume(const Volume& volume, const TransferTable& tfTable,
                        const KeyLight& keyLight, const LightVolumeParams& params,
                        Propagation propagation, int threads = 0);

/// The segment from f_b to f_e of a step lengthRatio = Delta / Delta0 (M24 as extended in
/// docs/model.md), integrated directly (no table): alpha = 1 - exp(-tau), tau the optical depth
/// of kappa = -ln(1 - alpha_tf) (alpha clamped as M5) along f linear over the segment; color =
/// the self-attenuated colour, integral C_tf d alpha / alpha; centroid = integral s d alpha /
/// alpha, s in [0, 1] from the segment's start, where the cues are sampled. f_b == f_e: the plain
/// sample's alpha and colour, with the centroid of a constant kappa.
struct Segment {
    double alpha;
    glm::dvec3 color;
    double centroid;
};
Segment integrateSegment(const TransferTable& tfTable, double fb, double fe, double lengthRatio);
/// The same over a table of the shared form (common/transfer_function.h), for tests.
Segment integrateSegment(const std::vector<glm::vec4>& tfTable, double fb, double fe,
                         double lengthRatio);

/// Renders one frame (M17-M23, and M24 with params.integration); threads = 0 uses all hardware
/// threads. params.lightStorage and shapeStorage are ignored: the reference stays in double
/// precision, the ground truth that the OpenCL renderer's half and 8-bit storage are measured
/// against (docs/model.md). The transfer function is evaluated from its control points by the
/// reference itself.
Image render(const Volume& volume, const TransferFunction& tf, const RenderParams& params,
             int threads = 0);
/// The same with a table of entries given by hand (tests of the march itself).
Image render(const Volume& volume, const std::vector<glm::vec4>& tfTable,
             const RenderParams& params, int threads = 0);
Image render(const Volume& volume, const TransferTable& tfTable, const RenderParams& params,
             int threads = 0);

} // namespace keylight::reference
