#pragma once
// The pre-integration table of M24 as extended in docs/model.md "Pre-integrated segments" (the
// self-attenuated segment colour and the opacity centroid where the cues are sampled) that the
// ray cast reads with KL_PREINTEGRATED: n x n entries over (f_b, f_e) for one step, built from
// prefix integrals of the transfer table whenever the transfer function or the step changes.
#include "common/params.h"

#include <glm/glm.hpp>
#include <vector>

namespace keylight {

/// Entries per axis of the segment table: the transfer table's own nodes, so that a segment the
/// brick classification calls transparent reads four exactly zero entries (skipping stays
/// bit-exact) and the table's prefix integrals are exact at its nodes (docs/model.md).
constexpr int kSegmentTableSize = 1024;
/// Floats per entry: (alpha c_seg.rgb, alpha_seg, alpha_seg s_c).
constexpr int kSegmentEntryFloats = 5;
/// Sub-intervals a segment is split into at most when it is built (docs/model.md: measured).
constexpr int kSegmentSubdivisions = 8;

/// Entry (i, j), row i = f_b, column j = f_e at f = i / (n - 1), for a segment of length
/// Delta = lengthRatio * Delta0 along which f runs linearly from f_b to f_e: with the extinction
/// per reference step kappa(f) = -ln(1 - alpha(f)) (alpha linear between the transfer table's
/// entries, clamped to 1 - 1e-7 as M5), tau(s) = lengthRatio * integral_0^s kappa(f(u)) du and
/// d alpha = exp(-tau) d tau over s in [0, 1]: alpha_seg = 1 - exp(-tau(1)), alpha c_seg =
/// integral C_tf d alpha (the self-attenuated colour), alpha s_c = integral s d alpha (s_c the
/// opacity centroid, where the cues are sampled). The integrals are sums over at most
/// `subdivisions` sub-intervals between table nodes (every node where |j - i| is smaller), each
/// with the exact optical depth from the prefix integral of kappa, its kappa-weighted mean colour
/// and the centroid of a constant kappa. The ray cast interpolates entries bilinearly and divides
/// by alpha_seg.
std::vector<float> segmentTable(const std::vector<glm::vec4>& transferTable, int n,
                                double lengthRatio, int subdivisions = kSegmentSubdivisions);

/// The length ratio Delta / Delta0 of the table an integration reads at a step: the step itself,
/// or half of it for Integration::Split (a segment's two halves).
double segmentLengthRatio(Integration integration, double stepScale);

/// The opacity centroid of a segment of constant kappa and optical depth tau in (0, inf):
/// integral of s d alpha / alpha = 1 / tau - exp(-tau) / (1 - exp(-tau)), 1/2 as tau -> 0.
double constantCentroid(double tau);

} // namespace keylight
