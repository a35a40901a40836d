// Light volume invariants (M12-M16) on small analytic media, for both propagations.
#include "reference/reference_renderer.h"
#include "tests/reference/reference_fixtures.h"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

using keylight::KeyLight;
using keylight::LightVolumeParams;
using keylight::Propagation;
using keylight::Volume;
using keylight::reference::LightVolume;
using keylight::reference::lightVolume;
using namespace keylight::test;

namespace {

glm::dvec3 at(const LightVolume& lv, int x, int y, int z) {
    return lv.L[(std::size_t(z) * lv.dims.y + y) * lv.dims.x + x];
}

KeyLight light(glm::dvec3 direction, glm::dvec3 intensity = {1, 1, 1}) {
    KeyLight k;
    k.direction = direction;
    k.intensity = intensity;
    return k;
}

LightVolumeParams lightParams(double scale, double softness, double chroma, double beta = 0.5) {
    LightVolumeParams p;
    p.scale = scale;
    p.softness = softness;
    p.chroma = chroma;
    p.rdrsBeta = beta;
    p.axisBlend = false; // the single sweep of M11-M16; blending has its own tests below
    return p;
}

// The sweep of docs/model.md, restated for the checks: propagation axis and direction.
struct SweepOrder {
    int k;
    int step;
};
SweepOrder sweepOrder(const Volume& v, double scale, glm::dvec3 direction) {
    const glm::ivec3 m = keylight::lightGridDims(v.dims, scale);
    const glm::dvec3 w = glm::normalize(direction) / (v.extent() / glm::dvec3(m));
    int k = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(w[a]) > std::abs(w[k]))
            k = a;
    return {k, w[k] >= 0 ? 1 : -1};
}

// Per-channel maximum of each slice, in sweep order.
std::vector<glm::dvec3> sliceMaxima(const LightVolume& lv, SweepOrder order) {
    const int mk = lv.dims[order.k];
    std::vector<glm::dvec3> maxima;
    for (int step = 0; step < mk; ++step) {
        const int slice = order.step > 0 ? step : mk - 1 - step;
        glm::dvec3 m(-1.0);
        for (int z = 0; z < lv.dims.z; ++z)
            for (int y = 0; y < lv.dims.y; ++y)
                for (int x = 0; x < lv.dims.x; ++x)
                    if (glm::ivec3(x, y, z)[order.k] == slice)
                        m = glm::max(m, at(lv, x, y, z));
        maxima.push_back(m);
    }
    return maxima;
}

// A soft ball: f falls from 1 at the centre to 0 at 0.4 of the box.
Volume ballVolume(int n) {
    return volumeFrom({n, n, n}, {1, 1, 1}, [=](int x, int y, int z) {
        const glm::dvec3 p = (glm::dvec3(x, y, z) + 0.5) / double(n) - 0.5;
        return float(std::clamp(1.0 - glm::length(p) / 0.4, 0.0, 1.0));
    });
}

double maxAbsDifference(const LightVolume& a, const LightVolume& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.L.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            d = std::max(d, std::abs(a.L[i][ch] - b.L[i][ch]));
    return d;
}

double meanAbsDifference(const LightVolume& a, const LightVolume& b) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.L.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            d += std::abs(a.L[i][ch] - b.L[i][ch]);
    return d / double(3 * a.L.size());
}

} // namespace

TEST_CASE("empty volume: L = I everywhere", "[light]") {
    const Volume v = noiseVolume({9, 7, 6}, {1, 0.6, 1.4});
    const auto table = constantTable({0.8f, 0.3f, 0.1f}, 0.0f);
    const glm::dvec3 intensity{0.9, 0.6, 0.3};
    for (auto propagation : {Propagation::Scattering, Propagation::RDRS10})
        for (glm::dvec3 dir :
             {glm::dvec3(1, 0, 0), glm::dvec3(-0.3, 0.8, -0.5), glm::dvec3(0.2, -0.1, -1)}) {
            const LightVolume lv = lightVolume(v, table, light(dir, intensity),
                                               lightParams(0.5, 1.0, 0.5, 0.3), propagation);
            REQUIRE(lv.dims == keylight::lightGridDims(v.dims, 0.5));
            for (const glm::dvec3& L : lv.L)
                for (int ch = 0; ch < 3; ++ch)
                    REQUIRE(L[ch] == Approx(intensity[ch]).epsilon(1e-14));
        }
}

TEST_CASE("L stays in [0, I]", "[light]") {
    const Volume v = noiseVolume({12, 10, 8}, {1, 0.7, 1.2});
    const auto table = rampTable(0.9f);
    const glm::dvec3 intensity{1.0, 0.7, 0.4};
    for (auto propagation : {Propagation::Scattering, Propagation::RDRS10})
        for (double softness : {0.0, 0.4, 1.0}) {
            const LightVolume lv = lightVolume(v, table, light({0.5, -0.7, 0.3}, intensity),
                                               lightParams(1.0, softness, 1.0), propagation);
            for (const glm::dvec3& L : lv.L)
                for (int ch = 0; ch < 3; ++ch) {
                    REQUIRE(L[ch] >= 0.0);
                    REQUIRE(L[ch] <= intensity[ch] * (1 + 1e-14));
                }
        }
}

TEST_CASE("the maximum over a slice never rises along the sweep", "[light]") {
    SECTION("homogeneous medium, oblique light, full blur") {
        const Volume v = volumeFrom({12, 10, 9}, {1, 0.8, 1.1}, [](int, int, int) { return 0.6f; });
        const auto table = rampTable(0.5f);
        for (glm::dvec3 dir :
             {glm::dvec3(0.7, -0.4, 0.3), glm::dvec3(-0.2, 0.9, 0.5), glm::dvec3(0.3, 0.3, -1)}) {
            for (double scale : {1.0, 0.5}) {
                const LightVolume lv = lightVolume(v, table, light(dir), lightParams(scale, 1, 0.5),
                                                   Propagation::Scattering);
                const auto maxima = sliceMaxima(lv, sweepOrder(v, scale, dir));
                for (std::size_t j = 1; j < maxima.size(); ++j)
                    for (int ch = 0; ch < 3; ++ch)
                        REQUIRE(maxima[j][ch] <= maxima[j - 1][ch] * (1 + 1e-14));
            }
        }
    }
    SECTION("any medium, light along an axis, hard shadow: L never rises cell by cell") {
        const Volume v = noiseVolume({10, 8, 7}, {1, 1, 1});
        const auto table = rampTable(0.8f);
        for (auto propagation : {Propagation::Scattering, Propagation::RDRS10}) {
            const LightVolume lv =
                lightVolume(v, table, light({0, -1, 0}), lightParams(1, 0, 0.5), propagation);
            for (int z = 0; z < 7; ++z)
                for (int y = 0; y + 1 < 8; ++y)
                    for (int x = 0; x < 10; ++x)
                        for (int ch = 0; ch < 3; ++ch)
                            REQUIRE(at(lv, x, y, z)[ch] <= at(lv, x, y + 1, z)[ch]);
            const auto maxima = sliceMaxima(lv, sweepOrder(v, 1, {0, -1, 0}));
            for (std::size_t j = 1; j < maxima.size(); ++j)
                REQUIRE(maxima[j].x <= maxima[j - 1].x);
        }
    }
}

TEST_CASE("behind an opaque wall the slice maximum rises again: borders read I (M12)", "[light]") {
    // Not a bug of the sweep but a consequence of M12 that limits M16's "never rises": with the
    // blur, the lateral border feeds I back into the shadow of a wall that fills a whole slice.
    const int n = 8;
    const Volume v =
        volumeFrom({n, n, n}, {1, 1, 1}, [](int x, int, int) { return x == 2 ? 1.0f : 0.0f; });
    const auto table =
        tableFrom([](double f) { return glm::vec4(1, 1, 1, f > 0.99 ? 1.0f : 0.0f); });
    const LightVolume lv =
        lightVolume(v, table, light({1, 0, 0}), lightParams(1, 1, 0), Propagation::Scattering);
    const auto maxima = sliceMaxima(lv, {0, 1});
    CHECK(maxima[3].x < 0.5);         // right behind the wall: only the border taps carry light
    CHECK(maxima[4].x > maxima[3].x); // and the next slice gathers more of them
}

TEST_CASE("hard shadow in a homogeneous medium: L = I (1 - alpha')^j per slice", "[light]") {
    const glm::ivec3 n{10, 6, 5};
    const glm::dvec3 s{1, 0.8, 1.2}; // Delta0 = 0.8
    const Volume v = volumeFrom(n, s, [](int, int, int) { return 0.5f; });
    const glm::vec3 colour{1.0f, 0.5f, 0.25f};
    const float alpha = 0.2f;
    const auto table = constantTable(colour, alpha);
    const glm::dvec3 intensity{1.0, 0.8, 0.6};
    const double chroma = 0.5;
    for (double scale : {1.0, 0.5})
        for (int sign : {1, -1}) {
            const LightVolume lv =
                lightVolume(v, table, light({sign, 0, 0}, intensity), lightParams(scale, 0, chroma),
                            Propagation::Scattering);
            const glm::ivec3 m = lv.dims;
            // Delta_l is the light cell size along x (data spacing / scale), not the data's.
            const double deltaL = 10.0 / m.x;
            const double oneMinusAlpha = std::pow(1.0 - double(alpha), deltaL / 0.8);
            for (int x = 0; x < m.x; ++x) {
                const int j = sign > 0 ? x : m.x - 1 - x;
                for (int z = 0; z < m.z; ++z)
                    for (int y = 0; y < m.y; ++y)
                        for (int ch = 0; ch < 3; ++ch) {
                            const double exponent = 1.0 + chroma * (1.0 - double(colour[ch]));
                            const double expected =
                                intensity[ch] * std::pow(oneMinusAlpha, exponent * j);
                            INFO("scale " << scale << " sign " << sign << " slice " << j);
                            REQUIRE(at(lv, x, y, z)[ch] == Approx(expected).epsilon(1e-12));
                        }
            }
        }
}

TEST_CASE("hard shadow along a diagonal: cells crossed inside the box, I beyond (M12)", "[light]") {
    // omega = (1,1,0)/sqrt2 on cubic cells: ties go to x, o = (1, 0), Delta_l = sqrt2. Cell (x, y)
    // traces back through min(x, y) cells before leaving the box, where the border gives I.
    const Volume v = volumeFrom({8, 8, 4}, {1, 1, 1}, [](int, int, int) { return 1.0f; });
    const auto table = constantTable({1, 1, 1}, 0.3f);
    const LightVolume lv =
        lightVolume(v, table, light({1, 1, 0}), lightParams(1, 0, 0.5), Propagation::Scattering);
    const double tau = std::pow(1.0 - double(0.3f), std::sqrt(2.0));
    for (int z = 0; z < 4; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
                INFO("cell " << x << "," << y << "," << z);
                REQUIRE(at(lv, x, y, z).x == Approx(std::pow(tau, std::min(x, y))).epsilon(1e-12));
            }
}

TEST_CASE("chroma 0 gives grey light; chroma > 0 takes the material's colour", "[light]") {
    const Volume v = noiseVolume({10, 9, 8}, {1, 1, 1});
    const auto table = rampTable(0.7f);
    const KeyLight k = light({0.4, 0.6, -0.7});
    const LightVolume grey =
        lightVolume(v, table, k, lightParams(0.5, 1, 0.0), Propagation::Scattering);
    for (const glm::dvec3& L : grey.L) {
        REQUIRE(L.x == L.y);
        REQUIRE(L.y == L.z);
    }
    // Red-only material: green and blue are absorbed harder, so the light turns red.
    const auto red = constantTable({1, 0, 0}, 0.3f);
    const LightVolume coloured =
        lightVolume(v, red, k, lightParams(0.5, 1, 1.0), Propagation::Scattering);
    const glm::dvec3 last = at(coloured, 2, 2, 0);
    CHECK(last.x > last.y);
    CHECK(last.y == Approx(last.z).epsilon(1e-14));
}

TEST_CASE("transposing volume and light transposes L", "[light]") {
    const glm::ivec3 n{12, 9, 7};
    const glm::dvec3 s{1, 0.7, 1.3};
    const Volume v = volumeFrom(n, s, hashNoise);
    const Volume t = volumeFrom({n.y, n.x, n.z}, {s.y, s.x, s.z},
                                [](int x, int y, int z) { return hashNoise(y, x, z); });
    const auto table = rampTable(0.8f);
    // Propagation along x (becomes y), along z (lateral axes swap roles), and backwards.
    for (glm::dvec3 dir :
         {glm::dvec3(0.9, 0.3, -0.2), glm::dvec3(0.2, -0.35, 0.9), glm::dvec3(-0.3, -0.8, 0.1)}) {
        for (auto propagation : {Propagation::Scattering, Propagation::RDRS10}) {
            const LightVolumeParams p = lightParams(0.5, 0.7, 0.5);
            const LightVolume a = lightVolume(v, table, light(dir), p, propagation);
            const LightVolume b =
                lightVolume(t, table, light({dir.y, dir.x, dir.z}), p, propagation);
            REQUIRE(b.dims == glm::ivec3(a.dims.y, a.dims.x, a.dims.z));
            for (int z = 0; z < a.dims.z; ++z)
                for (int y = 0; y < a.dims.y; ++y)
                    for (int x = 0; x < a.dims.x; ++x)
                        for (int ch = 0; ch < 3; ++ch)
                            REQUIRE(at(b, y, x, z)[ch] ==
                                    Approx(at(a, x, y, z)[ch]).epsilon(1e-12).margin(1e-15));
        }
    }
}

TEST_CASE("light exactly between two axes: both sweep axes agree within tolerance", "[light]") {
    // (1,1,0)/sqrt2 ties and sweeps along x; +-1e-9 in y or x forces y or x. The two sweeps
    // blur across different lateral axes, so they are close, not equal; the difference halves
    // when the resolution doubles (at a fixed optical depth).
    const Volume v = ballVolume(32);
    const auto table = rampTable(0.4f);
    for (double softness : {0.0, 1.0}) {
        const LightVolumeParams p = lightParams(1.0, softness, 0.5);
        const LightVolume tie = lightVolume(v, table, light({1, 1, 0}), p, Propagation::Scattering);
        const LightVolume alongX =
            lightVolume(v, table, light({1 + 1e-9, 1, 0}), p, Propagation::Scattering);
        const LightVolume alongY =
            lightVolume(v, table, light({1, 1 + 1e-9, 0}), p, Propagation::Scattering);
        CHECK(maxAbsDifference(tie, alongX) < 1e-8);
        const double maxDiff = maxAbsDifference(tie, alongY);
        const double meanDiff = meanAbsDifference(tie, alongY);
        INFO("softness " << softness << ": max |L_x - L_y| " << maxDiff << ", mean " << meanDiff);
        if (softness == 0.0) {
            CHECK(maxDiff < 1e-8); // measured 1.8e-9: only the 1e-9 perturbation differs
        } else {
            CHECK(maxDiff < 0.06);   // measured 0.053 (0.093 at 16^3, 0.033 at 64^3)
            CHECK(meanDiff < 0.007); // measured 0.0053 (0.0108 at 16^3, 0.0027 at 64^3)
        }
    }
}

TEST_CASE("RDRS10: empty volume gives I; beta = 1 is the scattering sweep; beta = 0 is grey",
          "[light]") {
    const Volume v = noiseVolume({9, 8, 7}, {1, 1, 1});
    const glm::dvec3 intensity{0.9, 0.6, 0.3};
    const KeyLight k = light({0.3, -0.5, 0.8}, intensity);
    for (double beta : {0.0, 0.3, 0.5, 1.0}) {
        const LightVolume lv = lightVolume(v, constantTable({1, 0, 0}, 0.0f), k,
                                           lightParams(0.5, 1, 0.5, beta), Propagation::RDRS10);
        for (const glm::dvec3& L : lv.L)
            for (int ch = 0; ch < 3; ++ch)
                REQUIRE(L[ch] == Approx(intensity[ch]).epsilon(1e-14));
    }
    const auto table = rampTable(0.8f);
    const LightVolume scatter =
        lightVolume(v, table, k, lightParams(0.5, 1, 0.5), Propagation::Scattering);
    const LightVolume rdrsOne =
        lightVolume(v, table, k, lightParams(0.5, 1, 0.5, 1.0), Propagation::RDRS10);
    CHECK(rdrsOne.L == scatter.L);
    // The direct term alone: grey attenuation of a coloured light.
    const LightVolume direct =
        lightVolume(v, table, k, lightParams(0.5, 1, 1.0, 0.0), Propagation::RDRS10);
    for (const glm::dvec3& L : direct.L) {
        REQUIRE(L.x / intensity.x == Approx(L.y / intensity.y).epsilon(1e-14));
        REQUIRE(L.x / intensity.x == Approx(L.z / intensity.z).epsilon(1e-14));
    }
}

TEST_CASE("RDRS10 direct term: hard shadow I (1 - alpha')^j whatever the softness", "[light]") {
    const Volume v = volumeFrom({8, 5, 4}, {1, 1, 1}, [](int, int, int) { return 0.5f; });
    const auto table = constantTable({1, 0.2f, 0.2f}, 0.25f);
    const LightVolume lv =
        lightVolume(v, table, light({0, 0, -1}), lightParams(1, 1, 1, 0.0), Propagation::RDRS10);
    for (int z = 0; z < 4; ++z)
        REQUIRE(at(lv, 3, 2, z).x == Approx(std::pow(0.75, 3 - z)).epsilon(1e-12));
}

TEST_CASE("light volume does not depend on the thread count", "[light]") {
    const Volume v = noiseVolume({14, 11, 9}, {1, 0.9, 1.1});
    const auto table = rampTable(0.6f);
    for (auto propagation : {Propagation::Scattering, Propagation::RDRS10}) {
        const LightVolumeParams p = lightParams(1, 0.8, 0.5);
        const LightVolume one = lightVolume(v, table, light({-0.4, 0.5, 0.7}), p, propagation, 1);
        const LightVolume many = lightVolume(v, table, light({-0.4, 0.5, 0.7}), p, propagation, 5);
        CHECK(one.L == many.L);
    }
}

// Axis blending (docs/model.md "Axis blending"): W_i from r_i = |w_i| / max |w|, smoothstep
// between rho0 = 0.75 and 1; cubic cells here, so w is omega.
namespace {

LightVolumeParams blended(double softness) {
    LightVolumeParams p = lightParams(1.0, softness, 0.5);
    p.axisBlend = true;
    return p;
}

LightVolume weightedSum(std::initializer_list<std::pair<double, const LightVolume*>> terms) {
    LightVolume sum = *terms.begin()->second;
    for (auto& L : sum.L)
        L = glm::dvec3(0.0);
    for (const auto& [w, lv] : terms)
        for (std::size_t i = 0; i < sum.L.size(); ++i)
            sum.L[i] += w * lv->L[i];
    return sum;
}

// omega = (cos theta, sin theta, 0.2) in degrees: the x/y switch is at 45.
glm::dvec3 inXY(double degrees) {
    const double t = degrees * 3.14159265358979323846 / 180.0;
    return {std::cos(t), std::sin(t), 0.2};
}

} // namespace

TEST_CASE("axis blending: outside the band it is the single sweep", "[light][blend]") {
    const Volume v = ballVolume(16);
    const auto table = rampTable(0.4f);
    for (glm::dvec3 dir : {glm::dvec3(1, 0.7, 0.2), glm::dvec3(-0.3, 0.2, -1)}) {
        const LightVolume a =
            lightVolume(v, table, light(dir), blended(1.0), Propagation::Scattering);
        const LightVolume b =
            lightVolume(v, table, light(dir), lightParams(1, 1, 0.5), Propagation::Scattering);
        CHECK(maxAbsDifference(a, b) == 0.0);
    }
}

TEST_CASE("axis blending: an exact tie is the mean of both sweeps, a corner of all three",
          "[light][blend]") {
    const Volume v = ballVolume(16);
    const auto table = rampTable(0.4f);
    const LightVolumeParams single = lightParams(1, 1, 0.5);
    auto sweep = [&](glm::dvec3 dir, const LightVolumeParams& p) {
        return lightVolume(v, table, light(dir), p, Propagation::Scattering);
    };
    // +1e-9 forces the single sweep's axis; the blend itself does not depend on the tie-break.
    const LightVolume x = sweep({1 + 1e-9, 1, 0.2}, single), y = sweep({1, 1 + 1e-9, 0.2}, single);
    CHECK(maxAbsDifference(sweep({1, 1, 0.2}, blended(1.0)), weightedSum({{0.5, &x}, {0.5, &y}})) <
          1e-7);
    REQUIRE(maxAbsDifference(x, y) > 1e-3); // the two sweeps differ, so the check above can fail
    const LightVolume cx = sweep({1 + 1e-9, 1, 1}, single), cy = sweep({1, 1 + 1e-9, 1}, single),
                      cz = sweep({1, 1, 1 + 1e-9}, single);
    CHECK(maxAbsDifference(sweep({1, 1, 1}, blended(1.0)),
                           weightedSum({{1.0 / 3, &cx}, {1.0 / 3, &cy}, {1.0 / 3, &cz}})) < 1e-7);
}

TEST_CASE("axis blending: L stays in [0, I]", "[light][blend]") {
    const Volume v = noiseVolume({12, 10, 8}, {1, 0.7, 1.2});
    const auto table = rampTable(0.9f);
    const glm::dvec3 intensity{1.0, 0.7, 0.4};
    for (glm::dvec3 dir : {glm::dvec3(0.8, -0.9, 0.1), glm::dvec3(-1, 0.9, 0.95)}) {
        const LightVolume lv =
            lightVolume(v, table, light(dir, intensity), blended(1.0), Propagation::Scattering);
        for (const glm::dvec3& L : lv.L)
            for (int ch = 0; ch < 3; ++ch) {
                REQUIRE(L[ch] >= 0.0);
                REQUIRE(L[ch] <= intensity[ch] * (1 + 1e-14));
            }
    }
}

TEST_CASE("axis blending: a 0.5 degree step across the axis switch no longer pops",
          "[light][blend]") {
    const Volume v = ballVolume(32);
    const auto table = rampTable(0.4f);
    auto change = [&](double from, double to, bool blend) {
        const LightVolumeParams p = blend ? blended(1.0) : lightParams(1, 1, 0.5);
        const LightVolume a = lightVolume(v, table, light(inXY(from)), p, Propagation::Scattering);
        const LightVolume b = lightVolume(v, table, light(inXY(to)), p, Propagation::Scattering);
        return std::pair{maxAbsDifference(a, b), meanAbsDifference(a, b)};
    };
    const auto awaySingle = change(29.75, 30.25, false), acrossSingle = change(44.75, 45.25, false);
    const auto awayBlend = change(29.75, 30.25, true), acrossBlend = change(44.75, 45.25, true);
    const auto bandBlend = change(39.75, 40.25, true), edgeBlend = change(36.62, 37.12, true);
    for (const auto& [name, c] : {std::pair{"single away", awaySingle},
                                  {"single across", acrossSingle},
                                  {"blended away", awayBlend},
                                  {"blended across", acrossBlend},
                                  {"blended in band", bandBlend},
                                  {"blended band edge", edgeBlend}})
        std::printf("%-18s max |dL| %.3g mean %.3g\n", name, c.first, c.second);
    // Measured (32^3 ball): single 0.0157 / 0.00159 away, 0.0644 / 0.00679 across; blended
    // across 0.0191 / 0.00150, in the band 0.0211 / 0.00191, at the band edge 0.0176 / 0.00160.
    CHECK(acrossSingle.second > 3 * awaySingle.second); // without blending the pop is real
    CHECK(acrossBlend.second < 1.25 * awayBlend.second);
    CHECK(acrossBlend.first < 0.5 * acrossSingle.first);
    CHECK(bandBlend.second < 1.5 * awayBlend.second);
    CHECK(edgeBlend.second < 1.25 * awayBlend.second);
}
