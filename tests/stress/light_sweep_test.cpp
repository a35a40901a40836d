// Light directions over the whole sphere (issue 6): exact axes, exact edge and corner diagonals,
// directions one ulp either side of a propagation-axis switch (isotropic and anisotropic grids),
// every octant, and a Fibonacci sweep. For each: M16 (L in [0, I], an empty volume gives I),
// finite output, and the OpenCL light volume within 1e-4 of the reference.
#include "tests/stress/stress.h"
#include "tests/support/volumes.h"

#include <cmath>

using namespace keylight;

namespace {

std::vector<glm::dvec3> sweepDirections() {
    std::vector<glm::dvec3> dirs;
    // Exact axes.
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0}) {
            glm::dvec3 d(0.0);
            d[a] = s;
            dirs.push_back(d);
        }
    // Exact edge diagonals (ties between two axes) and corner diagonals (ties between three), in
    // every octant.
    for (int a = 0; a < 3; ++a)
        for (double s : {1.0, -1.0})
            for (double t : {1.0, -1.0}) {
                glm::dvec3 d(0.0);
                d[a] = s;
                d[(a + 1) % 3] = t;
                dirs.push_back(d);
            }
    for (double x : {1.0, -1.0})
        for (double y : {1.0, -1.0})
            for (double z : {1.0, -1.0})
                dirs.push_back({x, y, z});
    // One ulp either side of each two-axis switch, with a third component, in every octant.
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (double toward : {0.0, 2.0})
            for (double sa : {1.0, -1.0})
                for (double sb : {1.0, -1.0}) {
                    glm::dvec3 d(0.0);
                    d[a] = sa;
                    d[b] = sb * std::nextafter(1.0, toward);
                    d[c] = 0.3 * sa;
                    dirs.push_back(d);
                }
    }
    // One ulp off the corner diagonal, per component.
    for (int a = 0; a < 3; ++a)
        for (double toward : {0.0, 2.0}) {
            glm::dvec3 d(-1.0, 1.0, -1.0);
            d[a] = std::nextafter(d[a], d[a] < 0 ? -toward : toward);
            dirs.push_back(d);
        }
    // Nearly axis-aligned: tiny lateral components (offsets of ~1e-300 and of one ulp).
    dirs.push_back({1.0, 1e-300, -1e-300});
    dirs.push_back({std::nextafter(0.0, 1.0), 0.0, -1.0});
    dirs.push_back({0.0, 1.0, std::numeric_limits<double>::epsilon()});
    // Fibonacci sphere.
    const int n = 120;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
        const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
        dirs.push_back({r * std::cos(golden * i), r * std::sin(golden * i), z});
    }
    return dirs;
}

std::string dirText(glm::dvec3 d) {
    std::ostringstream s;
    s.precision(17);
    s << d.x << "," << d.y << "," << d.z;
    return s.str();
}

} // namespace

TEST_CASE("light sweep over the sphere: M16 bounds and agreement", "[light-sweep]") {
    test::Worst worst("light sweep");
    const auto dirs = sweepDirections();
    const TransferFunction tf = test::rampTf({1, 0.6, 0.3}, {0.3, 0.7, 1.0}, 0.0, 0.9);
    const Volume medium = test::blobVolume({12, 10, 9}, {1, 1, 1}, 11);
    const Volume empty = test::volumeFrom({7, 6, 5}, {1, 1, 1}, [](int, int, int) { return 0.f; });
    Renderer rm(test::testContext(), medium, tf);
    test::applyTestVariant(rm);
    Renderer re(test::testContext(), empty, tf);
    test::applyTestVariant(re);
    for (const auto& dir : dirs)
        for (Mode mode : {Mode::GI, Mode::RDRS10})
            for (double scale : {1.0, 0.5}) {
                RenderParams p = test::smallParams();
                p.mode = mode;
                p.keyLight.direction = dir;
                p.keyLight.intensity = {1.0, 0.75, 0.5};
                p.light.scale = scale;
                // Axis blending on and off alternately, so both meet every kind of direction.
                p.light.axisBlend = (&dir - dirs.data() + int(mode == Mode::GI)) % 2 == 0;
                const std::string where = "direction " + dirText(dir) + " " + modeName(mode) +
                                          " scale " + std::to_string(scale) + " axis blend " +
                                          (p.light.axisBlend ? "on" : "off");
                test::checkLight(rm, medium, p, worst, "medium " + where);
                // M16: nothing in the way, so every cell receives exactly I.
                const auto cl = re.lightVolume(p);
                const auto ref = test::checkLight(re, empty, p, worst, "empty " + where);
                double off = 0.0;
                for (std::size_t i = 0; i < cl.size(); ++i)
                    for (int ch = 0; ch < 3; ++ch)
                        off = std::max({off, std::abs(cl[i][ch] - p.keyLight.intensity[ch]),
                                        std::abs(ref.L[i][ch] - p.keyLight.intensity[ch])});
                INFO("empty volume " << where);
                CHECK(off <= 1e-6);
            }
    // Anisotropic grid: the switch between x and y is where |w_x / c_x| = |w_y / c_y|.
    const Volume aniso = test::blobVolume({10, 8, 12}, {1.0, 2.0, 0.5}, 12);
    Renderer ra(test::testContext(), aniso, tf);
    test::applyTestVariant(ra);
    for (double toward : {0.0, 4.0})
        for (double sx : {1.0, -1.0})
            for (double sz : {1.0, -1.0})
                for (const glm::dvec3 d :
                     {glm::dvec3(sx, std::nextafter(2.0, toward), 0.2 * sz),
                      glm::dvec3(sx, 0.2, std::nextafter(0.5, toward / 4) * sz),
                      glm::dvec3(0.3 * sx, 2.0, 0.5 * sz)}) {
                    RenderParams p = test::smallParams();
                    p.mode = Mode::GI;
                    p.keyLight.direction = d;
                    p.light.scale = 1.0;
                    test::checkLight(ra, aniso, p, worst, "anisotropic direction " + dirText(d));
                }
}

// Denormals: an opaque-ish medium drives the light towards 0 by a factor (1 - alpha) per cell.
// Counts are printed for the report; the checks are the usual bounds and agreement.
TEST_CASE("light sweep through opaque media: denormals and underflow", "[light-sweep]") {
    test::Worst worst("opaque light sweep");
    const Volume full =
        test::volumeFrom({16, 16, 16}, {1, 1, 1}, [](int, int, int) { return 1.f; });
    for (double alpha : {0.9, 0.99, 0.999, 1.0}) {
        Renderer r(test::testContext(), full, test::constantTf({0.8, 0.5, 0.2}, alpha));
        test::applyTestVariant(r);
        for (const glm::dvec3 dir :
             {glm::dvec3(1, 0, 0), glm::dvec3(1, 1, 1), glm::dvec3(-0.3, 0.9, 0.2)})
            for (double chroma : {0.0, 1.0}) {
                RenderParams p = test::smallParams();
                p.mode = Mode::GI;
                p.keyLight.direction = dir;
                p.light.scale = 1.0;
                p.light.chroma = chroma;
                const std::string where = "alpha " + std::to_string(alpha) + " direction " +
                                          dirText(dir) + " chroma " + std::to_string(chroma);
                const auto ref = test::checkLight(r, full, p, worst, where);
                const auto cl = r.lightVolume(p);
                const auto a = test::checkLightValues(cl, p.keyLight.intensity);
                const auto b = test::checkLightValues(ref.L, p.keyLight.intensity);
                std::printf("denormals: %s: OpenCL float %zu subnormal, %zu zero of %zu; reference "
                            "double %zu subnormal, %zu zero\n",
                            where.c_str(), a.subnormal, a.zero, cl.size() * 3, b.subnormal, b.zero);
                // The image through such a medium must stay finite too.
                p.width = p.height = 8;
                test::checkRender(r, full, p, worst, "image " + where);
            }
    }
}

// The direction is normalized on use, so its magnitude must not matter: |d|^2 overflowing or
// underflowing double is no reason to fail or to produce NaN.
TEST_CASE("light directions of huge and tiny magnitude", "[light-sweep]") {
    test::Worst worst("light magnitudes");
    const TransferFunction tf = test::rampTf({1, 0.6, 0.3}, {0.3, 0.7, 1.0}, 0.0, 0.9);
    const Volume medium = test::blobVolume({9, 8, 7}, {1, 1, 1}, 13);
    Renderer r(test::testContext(), medium, tf);
    test::applyTestVariant(r);
    for (const glm::dvec3 d : {glm::dvec3(1e200, 1e200, 0), glm::dvec3(1e300, -2e300, 5e299),
                               glm::dvec3(3e-200, 1e-200, -2e-200),
                               glm::dvec3(std::numeric_limits<double>::denorm_min(), 0, 0)}) {
        RenderParams p = test::smallParams(6, 5);
        p.mode = Mode::GI;
        p.keyLight.direction = d;
        const std::string where = "direction " + dirText(d);
        INFO(where);
        try {
            test::checkLight(r, medium, p, worst, where);
            test::checkRender(r, medium, p, worst, where);
        } catch (const std::exception& e) {
            FAIL_CHECK(where << ": " << e.what());
        }
    }
}
