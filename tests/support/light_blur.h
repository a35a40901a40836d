#pragma once
// An analytic test of the light sweep's blur (M13, docs/model.md "Light volume"), shared by the
// reference renderer's test (tests/reference/light_blur_test.cpp) and the OpenCL one
// (tests/kernel/light_blur_test.cpp): a point of light spreading through empty slices.
//
// Setup. Data grid n = (N, N, S) with spacing (1, 1, 8) and light scale 1, so the light grid is
// the data grid and the sweep runs along z (k = z: |w_z| = |omega_z| / 8 dominates for the
// directions below). The entry slice is opaque (f = 1, alpha = 1) except one voxel (f = 0) at the
// centre; every other slice is empty (f = 0). A white table with alpha = f makes tau = 1 exactly
// in the empty slices (alpha = 0) and, in the opaque entry slice, tau = (1e-7)^(Delta_l/Delta0)
// with Delta_l/Delta0 >= 8: below 1e-56, 0 in float. So the slice after the entry holds a small
// spot of light (whatever the bilinear taps around the hole let through), plus light that enters
// from the border (clamp to border = I, M12), and nothing else (below 1e-56 of I).
//
// Expectation. In an empty slice every tau is 1, so M13 is a convolution:
//   L_K(a, b) = sum_t w_t Lprev(a - o_u + t_u, b - o_v + t_v).
// Per axis, with the marginal weights sigma (1 2 1)/4 + (1 - sigma) [t = 0] (mean 0, variance
// sigma * (1/4 + 1/4) = sigma / 2) and the bilinear read at a - o + t, which for o = n + f
// (n = floor(o)) mixes Lprev(a - n - 1 + t) with weight f and Lprev(a - n + t) with weight 1 - f
// (a two-tap kernel of mean -o and variance f (1 - f)), each slice
//   - keeps the mass (the weights sum to 1),
//   - moves the mean by +o (the light goes where the direction points),
//   - adds sigma / 2 + f (1 - f) cell^2 to the variance along each axis,
// since means and variances of convolved kernels add. A slice reads corners at most
// floor(|o|) + 1 <= 2 cells away, so over the 11 lit slices the spot stays within 22 cells of
// the centre and the border light within 22 cells of the border: with N = 112 the moments are
// taken over a window of radius 28 around the centre (cells 28..84) that holds all of the spot
// and none of the border light, and they follow the expectation up to rounding. The slice
// after the entry is the starting point (its spot's shape depends on the bilinear taps of the
// hole, which the recurrence then only convolves).
#include "common/volume.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <glm/glm.hpp>
#include <vector>

namespace keylight::test::blur {

constexpr int kLateral = 112, kSlices = 12, kRadius = 28;

/// The volume of the header comment for a sweep along +z (entry slice z = 0) or -z (z = S - 1).
inline Volume pointOfLight(bool towardsNegativeZ) {
    const int entry = towardsNegativeZ ? kSlices - 1 : 0, c = kLateral / 2;
    return volumeFrom({kLateral, kLateral, kSlices}, {1, 1, 8}, [=](int x, int y, int z) {
        return z == entry && !(x == c && y == c) ? 1.0f : 0.0f;
    });
}

/// The direction whose per-slice lateral offset in index space is (ou, ov) along z (sign sz):
/// w_i = omega_i / s_i with s = (1, 1, 8), so omega = (ou, ov, 8 sz) gives w_x / |w_z| = ou.
inline glm::dvec3 directionFor(double ou, double ov, int sz) {
    return glm::dvec3(ou, ov, 8.0 * sz);
}

struct Moments {
    double mass = 0, mean[2] = {0, 0}, var[2] = {0, 0};
};

/// Moments of channel `L(x, y)` over the window of radius kRadius around the grid centre.
inline Moments moments(const std::function<double(int, int)>& L) {
    Moments m;
    const int c = kLateral / 2;
    for (int pass = 0; pass < 2; ++pass)
        for (int y = c - kRadius; y <= c + kRadius; ++y)
            for (int x = c - kRadius; x <= c + kRadius; ++x) {
                const double l = L(x, y);
                if (pass == 0) {
                    m.mass += l;
                    m.mean[0] += l * x;
                    m.mean[1] += l * y;
                } else {
                    m.var[0] += l * (x - m.mean[0]) * (x - m.mean[0]);
                    m.var[1] += l * (y - m.mean[1]) * (y - m.mean[1]);
                }
                if (pass == 0 && y == c + kRadius && x == c + kRadius) {
                    m.mean[0] /= m.mass;
                    m.mean[1] /= m.mass;
                }
            }
    m.var[0] /= m.mass;
    m.var[1] /= m.mass;
    return m;
}

/// Variance added per slice along an axis with offset o and softness sigma.
inline double varianceGrowth(double o, double sigma) {
    const double f = o - std::floor(o);
    return sigma * 0.5 + f * (1.0 - f);
}

/// Checks the expectation of the header comment on slices z (light order) of a light volume
/// given as channel-0 values at (x, y, z); tol: absolute tolerance on the mean (cells) and the
/// variance (cell^2), relative on the mass. Returns the number of slices checked.
inline int checkSpread(const std::function<double(int, int, int)>& L, double ou, double ov, int sz,
                       double sigma, double tol) {
    const int first = sz > 0 ? 1 : kSlices - 2; // the slice after the entry slice
    const Moments m0 = moments([&](int x, int y) { return L(x, y, first); });
    INFO("slice after the entry: mass " << m0.mass << ", mean " << m0.mean[0] << "," << m0.mean[1]
                                        << ", variance " << m0.var[0] << "," << m0.var[1]);
    REQUIRE(m0.mass > 1e-5); // the spot exists
    // The border light stays out of the window (its edge is far from the window's).
    const int c = kLateral / 2;
    for (int x : {c - kRadius, c + kRadius})
        for (int y : {c - kRadius, c + kRadius})
            CHECK(L(x, y, sz > 0 ? kSlices - 1 : 0) <= 1e-30);
    int checked = 0;
    for (int j = 1; j < kSlices - 1; ++j) {
        const int z = first + sz * j;
        const Moments m = moments([&](int x, int y) { return L(x, y, z); });
        INFO("slice " << z << " (" << j << " after the first lit slice), offsets " << ou << ","
                      << ov << ", softness " << sigma << ": mass " << m.mass << ", mean "
                      << m.mean[0] << "," << m.mean[1] << ", variance " << m.var[0] << ","
                      << m.var[1]);
        CHECK(std::abs(m.mass / m0.mass - 1.0) <= tol);
        CHECK(std::abs(m.mean[0] - (m0.mean[0] + j * ou)) <= tol);
        CHECK(std::abs(m.mean[1] - (m0.mean[1] + j * ov)) <= tol);
        CHECK(std::abs(m.var[0] - (m0.var[0] + j * varianceGrowth(ou, sigma))) <= tol);
        CHECK(std::abs(m.var[1] - (m0.var[1] + j * varianceGrowth(ov, sigma))) <= tol);
        ++checked;
    }
    return checked;
}

/// The cases both tests run: (o_u, o_v, sweep sign, softness).
struct Case {
    double ou, ov;
    int sz;
    double sigma;
};
inline std::vector<Case> cases() {
    return {{0.0, 0.0, 1, 1.0},    {0.0, 0.0, -1, 0.5},  {0.25, -0.5, 1, 1.0},
            {0.25, -0.5, -1, 0.0}, {-0.75, 0.9, 1, 0.5}, {0.6, 0.3, -1, 1.0}};
}

} // namespace keylight::test::blur
