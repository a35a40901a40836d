// METHOD.md "what is recomputed when": each change enqueues exactly the kernels the table says.
#include "host/renderer.h"
#include "host/storage.h"
#include "tests/support/cl_fixture.h"
#include "tests/support/volumes.h"

#include <catch2/catch.hpp>

using namespace keylight;

namespace {

struct Counts {
    std::uint64_t shape, entry, transmit, gather, raycast, uploads;
    bool operator==(const Counts& o) const {
        return shape == o.shape && entry == o.entry && transmit == o.transmit &&
               gather == o.gather && raycast == o.raycast && uploads == o.uploads;
    }
};

std::ostream& operator<<(std::ostream& os, const Counts& c) {
    return os << "{shape " << c.shape << ", entry " << c.entry << ", transmit " << c.transmit
              << ", gather " << c.gather << ", raycast " << c.raycast << ", uploads " << c.uploads
              << "}";
}

// A slice of the light sweep is light_transmit + light_gather, or one light_step where the
// lanes fuse them (kernels/light_sweep.cl): each counts as one transmit and one gather.
Counts counts(ClContext& ctx) {
    const std::uint64_t steps = ctx.enqueues("light_step");
    return {ctx.enqueues("shape_filter"),
            ctx.enqueues("light_entry"),
            ctx.enqueues("light_transmit") + steps,
            ctx.enqueues("light_gather") + steps,
            ctx.enqueues("raycast"),
            ctx.uploads()};
}

} // namespace

TEST_CASE("each change recomputes only what the table says", "[recompute]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({20, 16, 12}, {1, 1, 1}, 5);
    Renderer renderer(ctx, v, test::rampTf({1, 1, 1}, {1, 0.5, 0.2}, 0.0, 0.5));
    ctx->resetStats();
    RenderParams p;
    p.width = 16;
    p.height = 16;
    p.mode = Mode::GI_L_O;
    p.keyLight.direction = {1, 0.2, 0.1}; // sweeps along x: 19 slices after the entry slice
    const std::uint64_t slices = 20 * 1 - 1;
    p.light.scale = 1.0;

    auto expectDelta = [&](const char* what, Counts before, Counts delta) {
        const Counts after = counts(*ctx);
        const Counts got{after.shape - before.shape,       after.entry - before.entry,
                         after.transmit - before.transmit, after.gather - before.gather,
                         after.raycast - before.raycast,   after.uploads - before.uploads};
        INFO(what);
        CHECK(got == delta);
    };

    Counts c = counts(*ctx);
    renderer.render(p);
    expectDelta("first frame: everything", c, {1, 1, slices, slices, 1, 0});

    c = counts(*ctx);
    p.camera.azimuthDeg += 25;
    p.camera.elevationDeg -= 10;
    p.camera.distance = 2.5;
    renderer.render(p);
    expectDelta("camera move: ray cast only", c, {0, 0, 0, 0, 1, 0});

    c = counts(*ctx);
    p.c = 0.1;
    p.fill.kd = 0.9;
    p.fill.position = glm::dvec3(5, 5, 5);
    p.width = 24;
    renderer.render(p);
    expectDelta("c, fill light, image size: ray cast only", c, {0, 0, 0, 0, 1, 0});

    c = counts(*ctx);
    p.mode = Mode::GI_L;
    renderer.render(p);
    p.mode = Mode::GI_O;
    renderer.render(p);
    expectDelta("mode among GI modes: ray cast only", c, {0, 0, 0, 0, 2, 0});

    c = counts(*ctx);
    p.keyLight.direction = {1, -0.3, 0.2};
    renderer.render(p);
    expectDelta("key light move: light sweep and ray cast", c, {0, 1, slices, slices, 1, 0});

    c = counts(*ctx);
    p.light.softness = 0.5;
    renderer.render(p);
    p.light.chroma = 0.1;
    renderer.render(p);
    expectDelta("softness, chroma: light sweep and ray cast", c,
                {0, 2, 2 * slices, 2 * slices, 2, 0});

    c = counts(*ctx);
    renderer.setTransferFunction(test::rampTf({1, 1, 1}, {0.2, 0.5, 1}, 0.0, 0.8));
    renderer.render(p);
    // Two uploads: the table and the brick occupancy it classifies (empty-space skipping).
    expectDelta("transfer function: upload, light sweep and ray cast", c,
                {0, 1, slices, slices, 1, 2});

    // M24's segment table joins the transfer-function row: built on the first pre-integrated
    // frame after a change (one build, one upload), not for a camera move or a Riemann frame.
    auto tables = [&] { return ctx->enqueues("preintegration"); };
    std::uint64_t t = tables();
    c = counts(*ctx);
    p.integration = Integration::Preintegrated;
    renderer.render(p);
    p.camera.azimuthDeg += 10;
    renderer.render(p);
    expectDelta("pre-integration on, camera move: one table upload, ray cast only", c,
                {0, 0, 0, 0, 2, 1});
    CHECK(tables() - t == 1);
    t = tables();
    c = counts(*ctx);
    renderer.setTransferFunction(test::rampTf({1, 1, 1}, {0.2, 0.5, 1}, 0.1, 0.8));
    renderer.render(p);
    expectDelta("transfer function, pre-integrated: three uploads, light sweep and ray cast", c,
                {0, 1, slices, slices, 1, 3});
    CHECK(tables() - t == 1);
    t = tables();
    c = counts(*ctx);
    p.integration = Integration::Riemann;
    renderer.render(p);
    p.integration = Integration::Preintegrated;
    renderer.render(p);
    expectDelta("integration switched off and on: ray cast only", c, {0, 0, 0, 0, 2, 0});
    CHECK(tables() - t == 0);
    // The table is for one step (docs/model.md): a step change builds it again, once.
    t = tables();
    const double step = p.stepScale;
    p.stepScale = 2.0 * step;
    renderer.render(p);
    renderer.render(p);
    CHECK(tables() - t == 1);
    // Two tables are kept (the viewer's drag preview doubles the step): back to the first step
    // and to the second again builds nothing.
    p.stepScale = step;
    renderer.render(p);
    p.stepScale = 2.0 * step;
    renderer.render(p);
    CHECK(tables() - t == 1);
    p.stepScale = step;
    p.integration = Integration::Riemann;

    c = counts(*ctx);
    p.light.scale = 0.5; // 10 slices along x
    renderer.render(p);
    expectDelta("light scale: light sweep and ray cast", c, {0, 1, 9, 9, 1, 0});

    c = counts(*ctx);
    // 20 x 16 cells at scale 1/2 is 10 x 8: index-space ratio |w_y|/|w_x| = 0.9 > 0.75 puts the
    // light in the blending band of x and y, so two sweeps (9 and 7 slices after the entry).
    p.keyLight.direction = {1, 0.9, 0.1};
    renderer.render(p);
    expectDelta("light in the x/y blending band: two sweeps", c, {0, 2, 9 + 7, 9 + 7, 1, 0});

    c = counts(*ctx);
    p.light.axisBlend = false;
    renderer.render(p);
    expectDelta("axis blending off: one sweep along x", c, {0, 1, 9, 9, 1, 0});

    c = counts(*ctx);
    p.mode = Mode::Local;
    renderer.render(p);
    expectDelta("LOCAL uses neither volume", c, {0, 0, 0, 0, 1, 0});

    c = counts(*ctx);
    p.mode = Mode::GI;
    renderer.render(p);
    expectDelta("back to GI: the light volume is still valid", c, {0, 0, 0, 0, 1, 0});
}

TEST_CASE("a mode without a cue never computes its volume", "[recompute]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({10, 10, 10}, {1, 1, 1}, 9);
    Renderer renderer(ctx, v, test::rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 0.5));
    ctx->resetStats();
    RenderParams p;
    p.width = p.height = 8;
    for (Mode mode : {Mode::GI, Mode::GI_L, Mode::Local, Mode::RDRS10}) {
        p.mode = mode;
        renderer.render(p);
    }
    CHECK(ctx->enqueues("shape_filter") == 0);
    p.mode = Mode::Local;
    Renderer local(ctx, v, test::rampTf({1, 1, 1}, {1, 1, 1}, 0.0, 0.5));
    ctx->resetStats();
    local.render(p);
    CHECK(ctx->enqueues("light_entry") == 0);
    CHECK(ctx->enqueues("shape_filter") == 0);
}

// Storage (docs/model.md "Storage precision"): a change repacks the float volume that is still
// valid; the light sweep and the shape filter do not run again, and c stays free with 8-bit g.
TEST_CASE("a storage change repacks without recomputing", "[recompute]") {
    auto ctx = test::testContext();
    const Volume v = test::blobVolume({20, 16, 12}, {1, 1, 1}, 5);
    Renderer renderer(ctx, v, test::rampTf({1, 1, 1}, {1, 0.5, 0.2}, 0.0, 0.5));
    ctx->resetStats();
    RenderParams p;
    p.width = p.height = 16;
    p.mode = Mode::GI_L_O;
    p.keyLight.direction = {1, 0.2, 0.1};
    p.light.scale = 1.0;
    const std::uint64_t slices = 19;
    struct Packs {
        std::uint64_t sweeps, filters, range, lightHalf, lightByte, shapeHalf, shapeByte, raycast;
        bool operator==(const Packs& o) const {
            return sweeps == o.sweeps && filters == o.filters && range == o.range &&
                   lightHalf == o.lightHalf && lightByte == o.lightByte &&
                   shapeHalf == o.shapeHalf && shapeByte == o.shapeByte && raycast == o.raycast;
        }
    };
    auto packs = [&] {
        return Packs{ctx->enqueues("light_transmit") + ctx->enqueues("light_step"),
                     ctx->enqueues("shape_filter"),
                     ctx->enqueues("shape_range"),
                     ctx->enqueues("light_pack_half"),
                     ctx->enqueues("light_pack_byte"),
                     ctx->enqueues("shape_pack_half"),
                     ctx->enqueues("shape_pack_byte"),
                     ctx->enqueues("raycast")};
    };
    auto expectDelta = [&](const char* what, Packs before, Packs delta) {
        const Packs a = packs();
        const Packs got{a.sweeps - before.sweeps,       a.filters - before.filters,
                        a.range - before.range,         a.lightHalf - before.lightHalf,
                        a.lightByte - before.lightByte, a.shapeHalf - before.shapeHalf,
                        a.shapeByte - before.shapeByte, a.raycast - before.raycast};
        INFO(what << ": sweeps " << got.sweeps << " filters " << got.filters << " range "
                  << got.range << " light packs " << got.lightHalf << "/" << got.lightByte
                  << " shape packs " << got.shapeHalf << "/" << got.shapeByte << " ray casts "
                  << got.raycast);
        CHECK(got == delta);
    };
    const bool halfG =
        !ctx->usesImages() || imageFormatWorks(*ctx, storageImageFormat(Storage::Half, false));

    Packs c = packs();
    renderer.render(p);
    expectDelta("first frame, float: sweep, filter, no pack", c, {slices, 1, 0, 0, 0, 0, 0, 1});

    c = packs();
    p.lightStorage = Storage::Half;
    renderer.render(p);
    p.lightStorage = Storage::Byte;
    renderer.render(p);
    expectDelta("light storage half, then 8-bit: two light packs, no sweep", c,
                {0, 0, 0, 1, 1, 0, 0, 2});

    c = packs();
    p.lightStorage = Storage::Float;
    renderer.render(p);
    p.lightStorage = Storage::Byte;
    renderer.render(p);
    expectDelta("back to float (the float light is still there), then 8-bit again: one pack", c,
                {0, 0, 0, 0, 1, 0, 0, 2});

    c = packs();
    p.camera.azimuthDeg += 40;
    renderer.render(p);
    expectDelta("camera move with 8-bit light: ray cast only", c, {0, 0, 0, 0, 0, 0, 0, 1});

    c = packs();
    p.keyLight.direction = {1, -0.3, 0.2};
    renderer.render(p);
    expectDelta("key light move with 8-bit light: sweep and pack", c,
                {slices, 0, 0, 0, 1, 0, 0, 1});

    c = packs();
    p.shapeStorage = Storage::Byte;
    renderer.render(p);
    expectDelta("g storage 8-bit: g range and pack, no filter", c, {0, 0, 1, 0, 0, 0, 1, 1});

    c = packs();
    p.c = -0.6;
    renderer.render(p);
    p.c = 1.5;
    renderer.render(p);
    expectDelta("c with 8-bit g: ray cast only", c, {0, 0, 0, 0, 0, 0, 0, 2});

    if (halfG) {
        c = packs();
        p.shapeStorage = Storage::Half;
        renderer.render(p);
        expectDelta("g storage half: pack, no filter", c, {0, 0, 0, 0, 0, 1, 0, 1});
    } else {
        WARN("half g not checked: the device samples single-channel half images wrongly");
    }

    c = packs();
    p.shapeStorage = Storage::Float;
    renderer.render(p);
    p.shapeStorage = Storage::Byte;
    renderer.render(p);
    expectDelta("g back to float, then 8-bit: the range is kept, one pack", c,
                {0, 0, 0, 0, 0, 0, 1, 2});

    c = packs();
    p.mode = Mode::GI;
    p.shapeStorage = Storage::Half;
    renderer.render(p);
    expectDelta("GI samples no g: its storage is not packed", c, {0, 0, 0, 0, 0, 0, 0, 1});

    c = packs();
    p.mode = Mode::Local;
    p.lightStorage = Storage::Half;
    renderer.render(p);
    expectDelta("LOCAL samples no light: its storage is not packed", c, {0, 0, 0, 0, 0, 0, 0, 1});
}
