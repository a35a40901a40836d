#pragma once
// The pre-integration tables of M24 (docs/model.md "Pre-integrated segments") that the ray cast
// reads with KL_PREINTEGRATED: one table of n x n float4 over (f_b, f_e), built from prefix
// integrals of the transfer table whenever the transfer function changes.
#include <glm/glm.hpp>
#include <vector>

namespace keylight {

/// Entries per axis of the segment table: the transfer table's own nodes, so that a segment the
/// brick classification calls transparent reads four exactly zero entries (skipping stays
/// bit-exact) and the table adds no error at its nodes (docs/model.md: the measured choice).
constexpr int kSegmentTableSize = 1024;

/// Entry (i, j), row i = f_b, column j = f_e at f = i / (n - 1) (x_i): with the extinction per
/// reference step kappa(f) = -ln(1 - alpha(f)) (alpha linear between the transfer table's
/// entries, clamped to 1 - 1e-7 as M5), w = (1 / (x_j - x_i)) * integral of kappa from x_i to
/// x_j (the mean K * Delta0) and rgb = the same mean of C_tf * kappa; on the diagonal kappa(x_i)
/// and C_tf(x_i) * kappa(x_i). The ray cast interpolates entries bilinearly and takes
/// c_seg = rgb / w, alpha_seg = 1 - exp(-(Delta / Delta0) * w).
std::vector<glm::vec4> segmentTable(const std::vector<glm::vec4>& transferTable, int n);

} // namespace keylight
