// The reference's own transfer function (reference/transfer_function.*) against values worked out
// by hand, and the shared table (common/transfer_function.cpp, which the OpenCL renderer uploads)
// against it: two evaluations written apart, so a wrong entry in either shows here and in every
// OpenCL-against-reference image test. VTK itself checks both (io_tf_vtk_reference*).
#include "common/transfer_function.h"
#include "reference/transfer_function.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <random>

using namespace keylight;

namespace {

TransferFunction twoPoints(ColorSpace space, glm::dvec3 c0, glm::dvec3 c1) {
    TransferFunction tf;
    tf.name = "two points";
    tf.colorSpace = space;
    tf.colors = {{0.0, c0}, {1.0, c1}};
    tf.opacity = {{0.0, 0.0}, {1.0, 1.0}};
    return tf;
}

// Random functions in every colour space: repeated x (steps), midpoints and sharpness at and
// near their ends, data-value points inside a wider window.
TransferFunction randomFunction(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const ColorSpace spaces[] = {ColorSpace::RGB, ColorSpace::HSV, ColorSpace::Lab,
                                 ColorSpace::Diverging, ColorSpace::Step};
    TransferFunction tf;
    tf.name = "random " + std::to_string(n);
    tf.colorSpace = spaces[n % 5];
    tf.hsvWrap = n % 2 == 1;
    tf.domain = n % 3 == 0 ? TfDomain::Normalized : TfDomain::DataValue;
    const double lo = tf.domain == TfDomain::Normalized ? 0.0 : -40.0;
    const double span = tf.domain == TfDomain::Normalized ? 1.0 : 100.0;
    std::vector<double> xs(2 + rng() % 7);
    for (double& x : xs)
        x = lo + span * std::round(u(rng) * 1000.0) / 1000.0;
    std::sort(xs.begin(), xs.end());
    if (xs.size() > 3 && n % 4 == 0)
        xs[2] = xs[1];
    for (double x : xs)
        tf.colors.push_back({x, {u(rng), u(rng), u(rng)}});
    std::vector<double> ox(2 + rng() % 6);
    for (double& x : ox)
        x = lo + span * std::round(u(rng) * 1000.0) / 1000.0;
    std::sort(ox.begin(), ox.end());
    const double mids[] = {0.5, 0.0, 1.0, 0.3},
                 sharps[] = {0.0, 1.0, 0.995, 0.005, 0.015, 0.985, 0.4};
    for (double x : ox)
        tf.opacity.push_back({x, u(rng), mids[rng() % 4], sharps[rng() % 7]});
    return tf;
}

// Largest difference over the entries between the shared (float) table and the reference's.
double tableDifference(const TransferFunction& tf, glm::dvec2 window, int* worstEntry) {
    const auto shared = tf.table(kTransferTableSize, window);
    const auto own = reference::transferTable(tf, window, kTransferTableSize);
    REQUIRE(shared.size() == own.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < own.size(); ++i)
        for (int c = 0; c < 4; ++c) {
            const double d = std::abs(double(shared[i][c]) - own[i][c]);
            if (d > worst) {
                worst = d;
                *worstEntry = int(i);
            }
        }
    return worst;
}

} // namespace

TEST_CASE("the reference's transfer function at hand-worked values", "[transfer]") {
    using reference::colourAt;
    using reference::opacityAt;
    const glm::dvec3 red(1, 0, 0), blue(0, 0, 1), white(1, 1, 1);
    // RGB: linear, end colours held outside the points.
    const TransferFunction rgb = twoPoints(ColorSpace::RGB, red, blue);
    CHECK(colourAt(rgb, 0.25) == glm::dvec3(0.75, 0.0, 0.25));
    CHECK(colourAt(rgb, -3.0) == red);
    CHECK(colourAt(rgb, 7.0) == blue);
    // Step: the colour of the point that ends the segment, also on the point itself.
    TransferFunction step = twoPoints(ColorSpace::Step, red, blue);
    step.colors.push_back({2.0, white});
    CHECK(colourAt(step, 0.0) == red);
    CHECK(colourAt(step, 1e-9) == blue);
    CHECK(colourAt(step, 1.0) == blue);
    CHECK(colourAt(step, 1.5) == white);
    // HSV: red (h 0) to magenta (h 5/6) halfway is h 5/12 the long way, 11/12 with HSVWrap.
    TransferFunction hsv = twoPoints(ColorSpace::HSV, red, glm::dvec3(1, 0, 1));
    const glm::dvec3 longWay = colourAt(hsv, 0.5); // h = 5/12: green-blue, (0, 1, 0.5)
    CHECK(longWay.r == Approx(0.0).margin(1e-12));
    CHECK(longWay.g == Approx(1.0));
    CHECK(longWay.b == Approx(0.5));
    hsv.hsvWrap = true;
    const glm::dvec3 shortWay = colourAt(hsv, 0.5); // h = 11/12: (1, 0, 0.5)
    CHECK(shortWay.r == Approx(1.0));
    CHECK(shortWay.g == Approx(0.0).margin(1e-12));
    CHECK(shortWay.b == Approx(0.5));
    // Lab: grey to grey stays grey, and white is white (VTK's D65 white point).
    const TransferFunction lab = twoPoints(ColorSpace::Lab, white, white);
    CHECK(glm::length(colourAt(lab, 0.3) - white) < 1e-4);
    // Diverging: two distinct saturated ends meet in a near-white (M = 88) at the middle.
    const glm::dvec3 mid = colourAt(twoPoints(ColorSpace::Diverging, red, blue), 0.5);
    CHECK(std::min({mid.r, mid.g, mid.b}) > 0.8);

    // Opacity: a midpoint of 0.25 puts the mean of the two values at a quarter of the segment;
    // sharpness 1 is a step there; clamped ends.
    TransferFunction o = rgb;
    o.opacity = {{0.0, 0.2, 0.25, 0.0}, {1.0, 0.6}};
    CHECK(opacityAt(o, 0.25) == Approx(0.4));
    CHECK(opacityAt(o, 0.125) == Approx(0.3)); // s = 0.25 of the first half
    CHECK(opacityAt(o, 0.625) == Approx(0.5)); // s = 0.75 of the second half
    CHECK(opacityAt(o, -1.0) == 0.2);
    CHECK(opacityAt(o, 2.0) == 0.6);
    o.opacity[0].sharpness = 1.0;
    CHECK(opacityAt(o, 0.2499) == 0.2);
    CHECK(opacityAt(o, 0.2501) == 0.6);
    // Sharpness in between: a Hermite curve through the mean at the midpoint, within the ends.
    o.opacity[0] = {0.0, 0.2, 0.5, 0.5};
    CHECK(opacityAt(o, 0.5) == Approx(0.4));
    CHECK(opacityAt(o, 0.1) > 0.2);
    CHECK(opacityAt(o, 0.1) < 0.25);

    // Data-value points are read at x_i = lo + f_i (hi - lo) of the window.
    TransferFunction data = rgb;
    data.domain = TfDomain::DataValue;
    data.colors = {{100.0, red}, {300.0, blue}};
    data.opacity = {{100.0, 0.0}, {300.0, 1.0}};
    const auto table = reference::transferTable(data, {0.0, 400.0}, 5); // x = 0, 100, ..., 400
    CHECK(table[0] == glm::dvec4(1, 0, 0, 0));
    CHECK(table[2] == glm::dvec4(0.5, 0, 0.5, 0.5));
    CHECK(table[4] == glm::dvec4(0, 0, 1, 1));
}

TEST_CASE("the shared table agrees with the reference's evaluation at float rounding",
          "[transfer]") {
    // The shared entries are VTK's values rounded to float: within 2^-24 of values in [0, 1].
    const double bound = std::ldexp(1.0, -24);
    double worst = 0.0;
    int count = 0;
    const auto check = [&](const TransferFunction& tf, glm::dvec2 window) {
        int entry = 0;
        const double d = tableDifference(tf, window, &entry);
        INFO(tf.name << " (" << colorSpaceName(tf.colorSpace) << "), window " << window.x << ", "
                     << window.y << ": entry " << entry << " differs by " << d);
        CHECK(d <= bound);
        worst = std::max(worst, d);
        ++count;
    };
    for (const auto& tf : paraViewPresets())
        check(tf, {0.0, 1.0});
    for (const auto& name : builtinTransferFunctionNames())
        check(builtinTransferFunction(name), {0.0, 1.0});
    std::mt19937_64 rng(18);
    for (int n = 0; n < 200; ++n)
        check(randomFunction(rng, n), {-50.0, 80.0});
    std::printf("transfer functions: %d tables, shared against reference max %.3g (bound %.3g)\n",
                count, worst, bound);
}
