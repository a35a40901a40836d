// Oblique orientation (issue 17): one analytic object stored in an axis-aligned grid and in a grid
// rotated obliquely about the same centre renders the same image, because both renderers turn the
// world-space camera and lights into the box's own frame (docs/model.md "World space and
// orientation"). The files are written by the test as NRRD and read back by readVolume.
#include "common/volume_io.h"
#include "compare/image_diff.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/test_support.h"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace keylight;
namespace fs = std::filesystem;

namespace {

const glm::ivec3 kDims{40, 36, 32};
const glm::dvec3 kSpacing{1.0, 1.25, 1.0};
const glm::dvec3 kCentre{7.0, -3.0, 11.0}; // world centre of both boxes

// The object in world coordinates relative to the centre: three smooth blobs of different size
// and weight, placed without symmetry so a wrong rotation or mirror shows. Inside radius 13, so
// it lies in both boxes whatever their rotation.
double object(glm::dvec3 p) {
    const glm::dvec3 c[3] = {{-4.0, 2.0, 1.0}, {5.0, -1.0, -3.0}, {0.0, -5.0, 5.0}};
    const double w[3] = {0.9, 0.7, 0.5}, r[3] = {4.0, 3.0, 2.5};
    double f = 0.0;
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3 d = p - c[i];
        f += w[i] * std::exp(-glm::dot(d, d) / (2.0 * r[i] * r[i]));
    }
    return std::min(f, 1.0);
}

glm::dmat3 rotationAbout(glm::dvec3 axis, double degrees) {
    const glm::dvec3 k = glm::normalize(axis);
    const double a = glm::radians(degrees), c = std::cos(a), s = std::sin(a);
    glm::dmat3 K(0.0); // cross-product matrix, column-major
    K[1][0] = k.z, K[2][0] = -k.y, K[0][1] = -k.z, K[2][1] = k.x, K[0][2] = k.y, K[1][2] = -k.x;
    return glm::dmat3(1.0) + s * K + (1.0 - c) * K * K;
}

std::string vec(glm::dvec3 v) {
    std::ostringstream o;
    o.precision(17);
    o << "(" << v.x << "," << v.y << "," << v.z << ")";
    return o.str();
}

// Samples the object at the voxel centres of a grid whose index axis k runs along column k of
// `rotation`, centred at kCentre, and writes it as float32 NRRD in LPS. The file's axes are
// permuted (file axis i = grid axis perm[i]) and flipped where flip[i], with the directions and
// origin to match, so the reader has to undo that as well.
fs::path writeGrid(const fs::path& path, const glm::dmat3& rotation, const int perm[3],
                   const bool flip[3]) {
    glm::dvec3 dirs[3];
    glm::ivec3 fileDims;
    const glm::dvec3 half = 0.5 * glm::dvec3(kDims - 1) * kSpacing;
    glm::dvec3 origin = kCentre - rotation * half; // voxel (0,0,0) of the grid
    for (int i = 0; i < 3; ++i) {
        const int k = perm[i];
        fileDims[i] = kDims[k];
        dirs[i] = rotation[k] * kSpacing[k] * (flip[i] ? -1.0 : 1.0);
        if (flip[i])
            origin += rotation[k] * kSpacing[k] * double(kDims[k] - 1);
    }
    std::vector<float> data(std::size_t(kDims.x) * kDims.y * kDims.z);
    std::size_t n = 0;
    for (int z = 0; z < fileDims[2]; ++z)
        for (int y = 0; y < fileDims[1]; ++y)
            for (int x = 0; x < fileDims[0]; ++x) {
                const glm::dvec3 p =
                    origin + double(x) * dirs[0] + double(y) * dirs[1] + double(z) * dirs[2];
                data[n++] = float(object(p - kCentre));
            }
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: float\ndimension: 3\nsizes: " << fileDims[0] << " " << fileDims[1]
        << " " << fileDims[2]
        << "\nspace: left-posterior-superior\nspace directions: " << vec(dirs[0]) << " "
        << vec(dirs[1]) << " " << vec(dirs[2]) << "\nspace origin: " << vec(origin)
        << "\nendian: little\nencoding: raw\n\n";
    out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size() * 4));
    return path;
}

Volume load(const fs::path& path) {
    Volume v = normalize(readVolume(path), glm::dvec2(0.0, 1.0));
    v.name = path.filename().string();
    return v;
}

TransferFunction smoothRamp() {
    TransferFunction tf;
    tf.name = "ramp";
    tf.colors = {{0.0, {0.9, 0.6, 0.3}}, {1.0, {0.4, 0.7, 1.0}}};
    tf.opacity = {{0.0, 0.0}, {0.1, 0.0}, {1.0, 0.35}};
    return tf;
}

RenderParams params(Mode mode) {
    RenderParams p;
    p.mode = mode;
    p.width = 64;
    p.height = 56;
    p.camera.azimuthDeg = 40;
    p.camera.elevationDeg = 25;
    p.camera.distance = 2.2;
    p.keyLight.direction = {0.5, -0.7, -0.6};
    p.stepScale = 0.25;
    p.earlyTermination = 0.0;
    return p;
}

// Bounds. Against the reference of the same (oblique) storage the project's image rule: float
// rounding only (max abs 5e-4, 80 dB). Against the axis-aligned storage the two images differ by
// the discretization, since the data is point-sampled on two different lattices:
// - the trilinear reconstruction, the central-difference gradient and the samples' positions
//   along a ray (from each box's own entry) are second order and small for this smooth object:
//   LOCAL, which uses nothing else, must meet the issue's 60 dB (measured 68.3);
// - the light volume lives on the index grid, and its sweep attenuates each slice with the medium
//   of the slice before it, which is first order in the light cell: the two storages' light
//   volumes differ by O(cell) (measured 50.8 dB for GI at light scale 1, 42.4 / 46.1 / 56.3 dB at
//   scales 1/4, 1/2, 2: the RMS difference falls by 1.5-1.9x per halving of the cell, approaching
//   first order's 2x). 60 dB would need scale ~4. So the GI modes must (a) meet 48 dB at scale 1
//   and (b) get at least 2.5 dB closer at scale 2, which a misplaced light or camera cannot do:
//   its error does not shrink with the light cell (unrotated: 24-25 dB at every scale).
constexpr double kE1Psnr = 80.0, kE1MaxAbs = 5e-4;
constexpr double kLocalPsnr = 60.0, kLightPsnr = 48.0, kRefinementGainDb = 2.5;

} // namespace

TEST_CASE("an object stored in an oblique grid renders as in the axis-aligned grid",
          "[orientation-agreement]") {
    const fs::path dir = test::scratchDir("orientation_oblique");
    const int identity[3] = {0, 1, 2}, permuted[3] = {1, 2, 0};
    const bool none[3] = {false, false, false}, flips[3] = {true, false, true};
    const glm::dmat3 rotation = rotationAbout({1.0, 2.0, 3.0}, 25.0);
    const Volume aligned = load(writeGrid(dir / "aligned.nrrd", glm::dmat3(1.0), identity, none));
    const Volume oblique = load(writeGrid(dir / "oblique.nrrd", rotation, identity, none));
    const Volume permutedOblique =
        load(writeGrid(dir / "oblique_permuted.nrrd", rotation, permuted, flips));
    REQUIRE(aligned.orientation == glm::dmat3(1.0));
    // The reader's reorder undoes the file's permutation and flips exactly and leaves the
    // rotation the grid was made with.
    CHECK(permutedOblique.f == oblique.f);
    for (int c = 0; c < 3; ++c) {
        CHECK(glm::length(oblique.orientation[c] - rotation[c]) < 1e-12);
        CHECK(glm::length(permutedOblique.orientation[c] - rotation[c]) < 1e-12);
    }

    const TransferFunction tf = smoothRamp();
    Renderer renderer(test::testContext(), oblique, tf);
    test::applyTestVariant(renderer);
    Volume unrotated = oblique; // how keylight placed it before: along the nearest axes
    unrotated.orientation = glm::dmat3(1.0);
    for (Mode mode : {Mode::Local, Mode::GI, Mode::GI_L_O}) {
        const bool light = cuesOf(mode).lightVolume;
        double psnr[2] = {0, 0};
        for (int refine = 0; refine < (light ? 2 : 1); ++refine) {
            RenderParams p = params(mode);
            p.light.scale = refine ? 2.0 : 1.0;
            const Image truth = reference::render(aligned, tf, p);
            const Image refOblique = reference::render(oblique, tf, p);
            const Image clOblique = renderer.render(p);
            const DiffMetrics e1 = compareImages(clOblique, refOblique);
            const DiffMetrics storage = compareImages(clOblique, truth);
            const DiffMetrics wrong = compareImages(reference::render(unrotated, tf, p), truth);
            std::printf("%-7s light scale %g [%s]: oblique opencl vs its reference %.2f dB (max "
                        "abs %.3g); oblique opencl vs aligned reference %.2f dB (max abs %.3g); "
                        "unrotated %.2f dB\n",
                        modeName(mode), p.light.scale, test::testVariant().name().c_str(), e1.psnr,
                        e1.maxAbs, storage.psnr, storage.maxAbs, wrong.psnr);
            INFO(modeName(mode) << " light scale " << p.light.scale);
            CHECK(e1.psnr >= kE1Psnr);
            CHECK(e1.maxAbs <= kE1MaxAbs);
            CHECK(wrong.psnr < 35.0); // the view tells a wrong placement apart
            psnr[refine] = storage.psnr;
        }
        INFO(modeName(mode) << ": " << psnr[0] << " dB at light scale 1, " << psnr[1]
                            << " dB at 2");
        if (!light) {
            CHECK(psnr[0] >= kLocalPsnr);
        } else {
            CHECK(psnr[0] >= kLightPsnr);
            CHECK(psnr[1] >= psnr[0] + kRefinementGainDb);
        }
    }
}

namespace {

// Runs `keylight render ARGS`, returning stdout and stderr together.
std::string runKeylight(const std::string& args) {
    const std::string command = std::string("'") + KEYLIGHT_BINARY + "' render " + args + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    std::string text;
    char buffer[512];
    while (std::fgets(buffer, sizeof buffer, pipe))
        text += buffer;
    INFO(text);
    REQUIRE(pclose(pipe) == 0);
    return text;
}

} // namespace

TEST_CASE("--profile prints the world box; a saved view's orientation is checked on load",
          "[orientation-agreement]") {
    const fs::path dir = test::scratchDir("orientation_cli");
    const int identity[3] = {0, 1, 2};
    const bool none[3] = {false, false, false};
    const glm::dmat3 rotation = rotationAbout({1.0, 2.0, 3.0}, 25.0);
    const fs::path file = writeGrid(dir / "oblique.nrrd", rotation, identity, none);
    const std::string out = (dir / "out.png").string();
    const std::string text = runKeylight(
        "'" + file.string() + "' --size 8x8 --mode LOCAL --profile --force -o '" + out + "'");
    // The box around the rotated box: centre kCentre, half width sum_k |R_ik| n_k s_k / 2.
    glm::dvec3 half(0.0);
    for (int k = 0; k < 3; ++k)
        half += glm::abs(rotation[k]) * (0.5 * double(kDims[k]) * kSpacing[k]);
    const std::size_t at = text.find("volume: world (LPS) box [");
    INFO(text);
    REQUIRE(at != std::string::npos);
    double lo[3], hi[3];
    REQUIRE(std::sscanf(text.c_str() + at,
                        "volume: world (LPS) box [%lf, %lf] x [%lf, %lf] x [%lf, %lf]", &lo[0],
                        &hi[0], &lo[1], &hi[1], &lo[2], &hi[2]) == 6);
    for (int a = 0; a < 3; ++a) {
        CHECK(lo[a] == Approx(kCentre[a] - half[a]).margin(1e-3));
        CHECK(hi[a] == Approx(kCentre[a] + half[a]).margin(1e-3));
    }
    CHECK(text.find("index axes oblique (up to 24.1 degrees") != std::string::npos);

    // A view saved with the volume axis-aligned, rendered with the oblique file: a warning.
    const fs::path view = dir / "aligned_view.json";
    {
        std::ofstream v(view);
        v << R"({"format": "keylight-view", "version": 1, "volume": ")" << file.string()
          << R"(", "orientation": {"space": "LPS", "index_to_world": [[1,0,0],[0,1,0],[0,0,1]],)"
          << R"( "origin": [0,0,0]}})";
    }
    const std::string warned = runKeylight("--view '" + view.string() +
                                           "' --size 8x8 --mode LOCAL --force -o '" + out + "'");
    CHECK(warned.find("warning: " + view.string() + ": the view was saved with the volume's") !=
          std::string::npos);
}
