// Randomized configurations (issue 6): at least 1,000 draws from the spaces of the other stress
// tests (volumes <= 12^3, images <= 16x16), each checked for finite output, pixels >= 0, the light
// volume in [0, I], and agreement with the reference. Configuration i uses the seed base + i; a
// failure prints it. KEYLIGHT_STRESS_SEED sets the base, KEYLIGHT_STRESS_COUNT the count, and
// KEYLIGHT_STRESS_ONLY=SEED runs that one configuration.
#include "tests/stress/stress.h"
#include "tests/support/volumes.h"

#include <cstdlib>
#include <random>

using namespace keylight;

namespace {

struct Config {
    Volume volume;
    TransferFunction tf;
    RenderParams params;
};

struct Draw {
    std::mt19937 rng;
    explicit Draw(std::uint32_t seed) : rng(seed) {}
    double u(double lo = 0, double hi = 1) { return std::uniform_real_distribution<>(lo, hi)(rng); }
    int i(int lo, int hi) { return std::uniform_int_distribution<>(lo, hi)(rng); }
    bool p(double prob) { return u() < prob; }
    double logU(double lo, double hi) { return std::exp(u(std::log(lo), std::log(hi))); }
    template <typename T> T pick(std::initializer_list<T> xs) {
        return *(xs.begin() + i(0, int(xs.size()) - 1));
    }
    glm::dvec3 unit() {
        std::normal_distribution<> n;
        glm::dvec3 d(n(rng), n(rng), n(rng));
        while (glm::length(d) < 1e-6)
            d = {n(rng), n(rng), n(rng)};
        return d;
    }
    glm::dvec3 colour() { return {u(), u(), u()}; }
    /// 0 or 1 exactly now and then, else uniform.
    double edgy() { return p(0.15) ? 0.0 : p(0.15) ? 1.0 : u(); }
};

Volume drawVolume(Draw& d) {
    const glm::ivec3 dims(d.i(1, 12), d.i(1, 12), d.i(1, 12));
    glm::dvec3 s(1.0);
    if (d.p(0.6))
        s = {d.logU(0.3, 3), d.logU(0.3, 3), d.logU(0.3, 3)};
    if (d.p(0.15))
        s[d.i(0, 2)] *= 10.0;
    const int kind = d.i(0, 8);
    const std::uint32_t seed = std::uint32_t(d.rng());
    Volume v;
    switch (kind) {
    case 0:
        v = test::randomVolume(dims, s, seed);
        v.name = "noise";
        break;
    case 1:
        v = test::blobVolume(dims, s, seed, d.i(1, 6));
        v.name = "blobs";
        break;
    case 2: {
        const float c = float(d.edgy());
        v = test::volumeFrom(dims, s, [&](int, int, int) { return c; });
        v.name = "constant " + std::to_string(c);
        break;
    }
    case 3:
        v = test::volumeFrom(dims, s, [](int x, int y, int z) { return float((x + y + z) % 2); });
        v.name = "checkerboard";
        break;
    case 4: {
        const int axis = d.i(0, 2), at = d.i(0, dims[axis] - 1);
        v = test::volumeFrom(dims, s, [&](int x, int y, int z) {
            return glm::ivec3(x, y, z)[axis] == at ? 1.f : 0.f;
        });
        v.name = "slab";
        break;
    }
    case 5: {
        const glm::ivec3 at(d.i(0, dims.x - 1), d.i(0, dims.y - 1), d.i(0, dims.z - 1));
        v = test::volumeFrom(
            dims, s, [&](int x, int y, int z) { return glm::ivec3(x, y, z) == at ? 1.f : 0.f; });
        v.name = "single voxel";
        break;
    }
    case 6:
        v = test::volumeFrom(dims, s, [](int, int, int) { return 0.f; });
        v.name = "empty";
        break;
    case 7: {
        const int axis = d.i(0, 2);
        v = test::volumeFrom(dims, s, [&](int x, int y, int z) {
            const int n = dims[axis];
            return n == 1 ? 0.5f : float(glm::ivec3(x, y, z)[axis]) / float(n - 1);
        });
        v.name = "ramp";
        break;
    }
    default:
        v = test::randomVolume(dims, s, seed, 0.4f, 0.6f); // values around one TF region
        v.name = "narrow noise";
        break;
    }
    return v;
}

TransferFunction drawTf(Draw& d) {
    TransferFunction tf;
    tf.domain = TfDomain::Normalized;
    switch (d.i(0, 5)) {
    case 0:
        tf = test::rampTf(d.colour(), d.colour(), d.edgy(), d.edgy());
        tf.name = "ramp";
        break;
    case 1:
        tf = test::constantTf(d.colour(), d.edgy());
        tf.name = "constant";
        break;
    case 2: {
        const int n = d.i(2, 6);
        std::vector<double> xs;
        for (int k = 0; k < n; ++k)
            xs.push_back(d.p(0.1) ? (k == 0 ? 0.0 : xs.back()) : d.u());
        std::sort(xs.begin(), xs.end());
        for (double x : xs) {
            tf.colors.push_back({x, d.p(0.2) ? glm::dvec3(d.pick({0.0, 1.0})) : d.colour()});
            tf.opacity.push_back({x, d.edgy()});
        }
        tf.name = "piecewise";
        break;
    }
    case 3: {
        const double h = 1.0 / (kTransferTableSize - 1), x = d.i(1, kTransferTableSize - 2) * h;
        tf.colors = {{0.0, d.colour()}, {1.0, d.colour()}};
        tf.opacity = {{x - h, 0.0}, {x, d.pick({1.0, 0.5})}, {x + h, 0.0}};
        tf.name = "spike";
        break;
    }
    case 4:
        tf = test::constantTf(d.colour(), d.pick({0.0, 1.0}));
        tf.name = "all transparent or all opaque";
        break;
    default: {
        const double x = d.u();
        tf.colors = {{0.0, d.colour()}, {x, d.colour()}, {x, d.colour()}, {1.0, d.colour()}};
        tf.opacity = {{0.0, d.edgy()}, {x, d.edgy()}, {x, d.edgy()}, {1.0, d.edgy()}};
        tf.name = "step";
        break;
    }
    }
    return tf;
}

glm::dvec3 drawDirection(Draw& d) {
    const double r = d.u();
    if (r < 0.6)
        return d.unit();
    glm::dvec3 v(0.0);
    if (r < 0.75) {
        v[d.i(0, 2)] = d.pick({1.0, -1.0});
        return v;
    }
    if (r < 0.9) { // an edge or corner diagonal
        for (int a = 0; a < 3; ++a)
            v[a] = d.pick({1.0, -1.0, 0.0});
        if (glm::length(v) == 0.0)
            v.x = 1.0;
        return v;
    }
    // One ulp either side of a switch between two axes.
    const int a = d.i(0, 2), b = (a + d.i(1, 2)) % 3;
    v[a] = d.pick({1.0, -1.0});
    v[b] = std::nextafter(d.pick({1.0, -1.0}), d.pick({0.0, 2.0, -2.0}));
    v[3 - a - b] = d.u(-0.9, 0.9);
    return v;
}

RenderParams drawParams(Draw& d) {
    RenderParams p;
    p.mode = allModes()[std::size_t(d.i(0, 5))];
    p.width = d.i(1, 16);
    p.height = d.i(1, 16);
    p.keyLight.direction = drawDirection(d);
    if (d.p(0.3))
        p.keyLight.intensity = {d.u(0, 2), d.u(0, 2), d.u(0, 2)};
    p.light.scale = d.p(0.75) ? d.pick({1.0, 0.5, 0.25}) : d.logU(1.0 / 64, 1.0);
    p.light.softness = d.edgy();
    p.light.chroma = d.edgy();
    p.light.rdrsBeta = d.edgy();
    p.light.axisBlend = d.p(0.5);
    p.camera.azimuthDeg = d.u(0, 360);
    p.camera.elevationDeg = d.p(0.1) ? d.pick({-90.0, 90.0}) : d.u(-90, 90);
    p.camera.distance = d.logU(0.2, 10);
    p.camera.fovDeg = d.u(1, 120);
    p.camera.orthographic = d.p(0.3);
    p.camera.up = d.pick(
        {UpAxis::PosX, UpAxis::NegX, UpAxis::PosY, UpAxis::NegY, UpAxis::PosZ, UpAxis::NegZ});
    p.stepScale = d.logU(1.0 / 64, 4);
    p.c = d.u(-1, 2);
    p.phaseG = d.p(0.5) ? 0.0 : d.u(-0.6, 0.6);
    p.fill.ka = d.u();
    p.fill.kd = d.u();
    p.fill.ks = d.u();
    p.fill.shininess = d.logU(1, 1000);
    if (d.p(0.2))
        p.fill.position = glm::dvec3(d.u(-20, 20), d.u(-20, 20), d.u(-20, 20));
    p.background = d.colour();
    p.earlyTermination = d.p(0.8) ? 0.0 : d.pick({1e-3, 0.1});
    return p;
}

Config drawConfig(std::uint32_t seed) {
    Draw d(seed);
    Config c;
    c.volume = drawVolume(d);
    c.tf = drawTf(d);
    c.params = drawParams(d);
    return c;
}

std::uint32_t envNumber(const char* name, std::uint32_t fallback) {
    const char* v = std::getenv(name);
    return v && *v ? std::uint32_t(std::strtoul(v, nullptr, 10)) : fallback;
}

} // namespace

TEST_CASE("randomized configurations agree with the reference", "[random]") {
    test::Worst worst("random configurations");
    const std::uint32_t base = envNumber("KEYLIGHT_STRESS_SEED", 20160601);
    std::uint32_t count = envNumber("KEYLIGHT_STRESS_COUNT", 1000);
    std::uint32_t first = base;
    if (const char* only = std::getenv("KEYLIGHT_STRESS_ONLY"); only && *only) {
        first = std::uint32_t(std::strtoul(only, nullptr, 10));
        count = 1;
    }
    for (std::uint32_t seed = first; seed < first + count; ++seed) {
        const Config c = drawConfig(seed);
        const std::string where = "seed " + std::to_string(seed) +
                                  " (KEYLIGHT_STRESS_ONLY=" + std::to_string(seed) +
                                  "): " + test::describe(c.volume) + ", " + c.tf.name + " tf, " +
                                  test::describe(c.params);
        INFO(where);
        try {
            Renderer r(test::testContext(), c.volume, c.tf);
            test::applyTestVariant(r);
            test::checkLight(r, c.volume, c.params, worst, where);
            test::checkRender(r, c.volume, c.params, worst, where);
        } catch (const std::exception& e) {
            FAIL_CHECK("exception: " << e.what());
        }
    }
}

// Hidden diagnostics for a failing seed (KEYLIGHT_STRESS_ONLY=SEED stress_tests
// "[.random-diagnose]"): the pixels that differ, the reference at the worst pixel under small
// nudges, the final transmittance of both renderers (KEYLIGHT_DIAGNOSE_ET=1 also sweeps the
// early-termination threshold), and the worst light-volume cell.
TEST_CASE("diagnose one random configuration", "[.random-diagnose]") {
    const std::uint32_t seed = envNumber("KEYLIGHT_STRESS_ONLY", 0);
    const Config c = drawConfig(seed);
    std::printf("%s, %s tf, %s\n", test::describe(c.volume).c_str(), c.tf.name.c_str(),
                test::describe(c.params).c_str());
    Renderer r(test::testContext(), c.volume, c.tf);
    test::applyTestVariant(r);
    const Image cl = r.render(c.params);
    const Image ref = reference::render(c.volume, r.transferFunction(), c.params, 1);
    int wx = 0, wy = 0;
    double worst = -1;
    for (int y = 0; y < cl.height; ++y)
        for (int x = 0; x < cl.width; ++x)
            for (int ch = 0; ch < 3; ++ch) {
                const double d = std::abs(double(cl.pixel(x, y)[ch]) - ref.pixel(x, y)[ch]);
                if (d > 1e-4)
                    std::printf("pixel %d,%d ch %d: cl %.6f ref %.6f\n", x, y, ch,
                                cl.pixel(x, y)[ch], ref.pixel(x, y)[ch]);
                if (d > worst) {
                    worst = d;
                    wx = x;
                    wy = y;
                }
            }
    auto nudged = [&](const char* what, RenderParams p) {
        const Image n = reference::render(c.volume, r.transferFunction(), p, 1);
        std::printf("  %-24s ref %.6f %.6f %.6f\n", what, n.pixel(wx, wy)[0], n.pixel(wx, wy)[1],
                    n.pixel(wx, wy)[2]);
    };
    std::printf("worst pixel %d,%d: cl %.6f %.6f %.6f\n", wx, wy, cl.pixel(wx, wy)[0],
                cl.pixel(wx, wy)[1], cl.pixel(wx, wy)[2]);
    RenderParams p = c.params;
    nudged("as given", p);
    for (double f : {1 - 1e-6, 1 + 1e-6}) {
        p = c.params;
        p.stepScale *= f;
        nudged("step *(1 +- 1e-6)", p);
    }
    for (double f : {1 - 1e-4, 1 + 1e-4}) {
        p = c.params;
        p.earlyTermination *= f;
        nudged("early *(1 +- 1e-4)", p);
    }
    for (double f : {-1e-5, 1e-5}) {
        p = c.params;
        p.camera.azimuthDeg += f;
        nudged("azimuth +- 1e-5", p);
    }
    for (double f : {-1e-5, 1e-5}) {
        p = c.params;
        p.camera.elevationDeg = std::clamp(p.camera.elevationDeg + f, -90.0, 90.0);
        nudged("elevation +- 1e-5", p);
    }
    for (double f : {1 - 1e-6, 1 + 1e-6}) {
        p = c.params;
        p.camera.distance *= f;
        nudged("distance *(1 +- 1e-6)", p);
    }
    for (double f : {1 - 1e-6, 1 + 1e-6}) {
        p = c.params;
        p.c += f - 1;
        nudged("c +- 1e-6", p);
    }
    {
        p = c.params;
        p.background = {0, 0, 0};
        const Image a0 = r.render(p), r0 = reference::render(c.volume, r.transferFunction(), p, 1);
        p.background = {1, 1, 1};
        const Image a1 = r.render(p), r1 = reference::render(c.volume, r.transferFunction(), p, 1);
        std::printf("  final transmittance: cl %.6f ref %.6f; colour without background: cl %.6f "
                    "ref %.6f\n",
                    a1.pixel(wx, wy)[0] - a0.pixel(wx, wy)[0],
                    r1.pixel(wx, wy)[0] - r0.pixel(wx, wy)[0], a0.pixel(wx, wy)[0],
                    r0.pixel(wx, wy)[0]);
    }
    if (std::getenv("KEYLIGHT_DIAGNOSE_ET"))
        for (double et = 0.5; et > 0.02; et *= 0.97) {
            p = c.params;
            p.earlyTermination = et;
            p.background = {0, 0, 0};
            const Image a0 = r.render(p),
                        r0 = reference::render(c.volume, r.transferFunction(), p, 1);
            p.background = {1, 1, 1};
            const Image a1 = r.render(p),
                        r1 = reference::render(c.volume, r.transferFunction(), p, 1);
            std::printf("  et %.5f: final T cl %.6f ref %.6f\n", et,
                        a1.pixel(wx, wy)[0] - a0.pixel(wx, wy)[0],
                        r1.pixel(wx, wy)[0] - r0.pixel(wx, wy)[0]);
        }
    {
        p = c.params;
        p.earlyTermination = 0;
        nudged("no early termination", p);
        const Image n = r.render(p);
        std::printf("  %-24s cl  %.6f\n", "no early termination", n.pixel(wx, wy)[0]);
    }
}

TEST_CASE("diagnose the light volume of one random configuration", "[.random-diagnose-light]") {
    const std::uint32_t seed = envNumber("KEYLIGHT_STRESS_ONLY", 0);
    Config c = drawConfig(seed);
    std::printf("%s, %s tf, %s\n", test::describe(c.volume).c_str(), c.tf.name.c_str(),
                test::describe(c.params).c_str());
    for (const auto& o : c.tf.opacity)
        std::printf("  opacity point x %.9f alpha %g\n", o.x, o.alpha);
    Renderer r(test::testContext(), c.volume, c.tf);
    test::applyTestVariant(r);
    const auto cl = r.lightVolume(c.params);
    const auto ref = reference::lightVolume(c.volume, r.transferFunction(), c.params.keyLight,
                                            c.params.light, test::propagationOf(c.params.mode), 1);
    std::size_t worst = 0;
    double d = -1;
    for (std::size_t i = 0; i < cl.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            if (std::abs(cl[i][ch] - ref.L[i][ch]) > d) {
                d = std::abs(cl[i][ch] - ref.L[i][ch]);
                worst = i;
            }
    const glm::ivec3 m = ref.dims;
    std::printf("light dims %d %d %d, worst cell %zu = (%zu, %zu, %zu): cl %.6f %.6f %.6f ref %.6f "
                "%.6f %.6f\n",
                m.x, m.y, m.z, worst, worst % m.x, (worst / m.x) % m.y,
                worst / (std::size_t(m.x) * m.y), cl[worst].x, cl[worst].y, cl[worst].z,
                ref.L[worst].x, ref.L[worst].y, ref.L[worst].z);
    int bad = 0;
    for (std::size_t i = 0; i < cl.size(); ++i)
        if (std::abs(cl[i].x - ref.L[i].x) > 1e-4)
            ++bad;
    std::printf("%d of %zu cells differ by > 1e-4\n", bad, cl.size());
}
