#include "viewer/view_controls.h"

#include "host/raycast.h"

#include <algorithm>
#include <cmath>

namespace keylight::viewer {

namespace {

/// Rodrigues: v rotated by `angle` radians about the unit `axis` (right-handed).
glm::dvec3 rotate(glm::dvec3 v, glm::dvec3 axis, double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}

/// The camera basis (only directions matter, so any extent will do).
CameraFrame frameOf(const Camera& camera) {
    return cameraFrame(camera, glm::dvec3(1.0));
}

glm::dvec3 onArcball(glm::dvec2 p) {
    const double r2 = glm::dot(p, p);
    if (r2 <= 1.0)
        return {p.x, p.y, std::sqrt(1.0 - r2)};
    const glm::dvec2 q = p / std::sqrt(r2);
    return {q.x, q.y, 0.0};
}

} // namespace

void orbit(Camera& camera, glm::dvec2 d, glm::ivec2 size) {
    // Dragging right turns the object right: the eye moves the other way round.
    camera.azimuthDeg -= d.x / double(std::max(size.x, 1)) * kOrbitDegPerImage;
    camera.azimuthDeg = std::remainder(camera.azimuthDeg, 360.0);
    camera.elevationDeg =
        std::clamp(camera.elevationDeg + d.y / double(std::max(size.y, 1)) * kOrbitDegPerImage,
                   -kMaxElevationDeg, kMaxElevationDeg);
}

void zoom(Camera& camera, double notches) {
    camera.distance = std::clamp(camera.distance * std::pow(kZoomPerNotch, -notches), 0.05, 1e5);
}

glm::dvec3 rotateLightOnImage(const Camera& camera, glm::dvec3 direction, glm::dvec2 d,
                              glm::ivec2 size) {
    const CameraFrame f = frameOf(camera);
    const double perPixel = glm::radians(kOrbitDegPerImage);
    // +angle about up moves the light's side of the sphere right, +angle about right moves it
    // down (image y grows downwards), so the light follows the mouse.
    glm::dvec3 w = rotate(direction, f.up, d.x / double(std::max(size.x, 1)) * perPixel);
    w = rotate(w, f.right, d.y / double(std::max(size.y, 1)) * perPixel);
    return w;
}

GizmoPoint lightOnGizmo(const Camera& camera, glm::dvec3 direction) {
    const CameraFrame f = frameOf(camera);
    const double len = glm::length(direction);
    const glm::dvec3 p = len > 0 ? -direction / len : glm::dvec3(0, 0, 1);
    return {{glm::dot(p, f.right), glm::dot(p, f.up)}, glm::dot(p, -f.forward) >= 0.0};
}

glm::dvec3 rotateLightOnGizmo(const Camera& camera, glm::dvec3 direction, glm::dvec2 from,
                              glm::dvec2 to) {
    const glm::dvec3 a = onArcball(from), b = onArcball(to);
    const glm::dvec3 axisView = glm::cross(a, b);
    const double s = glm::length(axisView);
    if (s < 1e-12)
        return direction;
    const double angle = std::atan2(s, glm::dot(a, b));
    const CameraFrame f = frameOf(camera);
    const glm::dvec3 v = axisView / s;
    const glm::dvec3 axis = v.x * f.right + v.y * f.up - v.z * f.forward;
    return rotate(direction, glm::normalize(axis), angle);
}

std::optional<Mode> toggleCue(Mode mode, int cue, std::string* reason) {
    Cues c = cuesOf(mode);
    bool gi = c.lightVolume, l = c.local, o = c.object;
    if (cue == 1)
        gi = !gi;
    else if (cue == 2)
        l = !l;
    else if (cue == 3)
        o = !o;
    auto why = [&](const char* text) {
        if (reason)
            *reason = text;
        return std::nullopt;
    };
    if (!gi && o)
        return why("the O cue needs GI (no mode has O without the light volume)");
    if (!gi && !l)
        return why("at least one of the GI and L cues must stay on");
    if (!gi)
        return Mode::Local;
    if (l && o)
        return Mode::GI_L_O;
    if (l)
        return Mode::GI_L;
    if (o)
        return Mode::GI_O;
    return Mode::GI;
}

RenderParams previewParams(const RenderParams& full, bool lightMoving) {
    RenderParams p = full;
    p.width = std::max(1, full.width / 2);
    p.height = std::max(1, full.height / 2);
    p.stepScale = full.stepScale * 2.0;
    // A light drag sweeps on every move: at half the light scale (an eighth of the cells) it
    // stays fluid; the full light follows when the drag ends. Other drags keep the full light,
    // which is already swept.
    if (lightMoving && full.light.scale >= 0.5)
        p.light.scale = full.light.scale / 2.0;
    return p;
}

Image upscale(const Image& src, int width, int height) {
    Image out(width, height);
    if (src.width <= 0 || src.height <= 0)
        return out;
    for (int y = 0; y < height; ++y) {
        const double sy =
            std::clamp((y + 0.5) * src.height / height - 0.5, 0.0, double(src.height - 1));
        const int y0 = int(sy), y1 = std::min(y0 + 1, src.height - 1);
        const double fy = sy - y0;
        for (int x = 0; x < width; ++x) {
            const double sx =
                std::clamp((x + 0.5) * src.width / width - 0.5, 0.0, double(src.width - 1));
            const int x0 = int(sx), x1 = std::min(x0 + 1, src.width - 1);
            const double fx = sx - x0;
            const float *a = src.pixel(x0, y0), *b = src.pixel(x1, y0), *c = src.pixel(x0, y1),
                        *d = src.pixel(x1, y1);
            float* o = out.pixel(x, y);
            for (int k = 0; k < 3; ++k)
                o[k] = float((1 - fy) * ((1 - fx) * a[k] + fx * b[k]) +
                             fy * ((1 - fx) * c[k] + fx * d[k]));
        }
    }
    return out;
}

} // namespace keylight::viewer
