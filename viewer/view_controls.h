#pragma once
// The viewer's interaction model without any window code: how drags move the camera and the key
// light, how the 1/2/3 keys map to modes, and the preview level of detail (issue 5).
#include "common/image.h"
#include "common/params.h"

#include <glm/glm.hpp>
#include <optional>
#include <string>

namespace keylight::viewer {

/// Orbit: a drag across the whole image width turns the azimuth by this many degrees (and the
/// height the elevation, clamped to +-kMaxElevationDeg so the up axis never flips).
constexpr double kOrbitDegPerImage = 180.0;
constexpr double kMaxElevationDeg = 89.0;
/// One wheel notch scales the distance by this factor.
constexpr double kZoomPerNotch = 1.1;

/// Left-drag by (dx, dy) image pixels on an image of the given size.
void orbit(Camera& camera, glm::dvec2 deltaPixels, glm::ivec2 imageSize);
/// Wheel by `notches` (positive: closer).
void zoom(Camera& camera, double notches);
/// Shift+left-drag: rotates the light direction about the view's up axis (dx) and right axis
/// (dy), by kOrbitDegPerImage per image extent; keeps |direction|.
glm::dvec3 rotateLightOnImage(const Camera& camera, glm::dvec3 direction, glm::dvec2 deltaPixels,
                              glm::ivec2 imageSize);

/// The light gizmo: a sphere seen from the camera. Gizmo coordinates are in [-1, 1]^2, x right,
/// y up; the dot shows where the light comes from (-direction) in view space.
struct GizmoPoint {
    glm::dvec2 xy; ///< on the disk
    bool front;    ///< true: the light is on the viewer's side of the volume
};
GizmoPoint lightOnGizmo(const Camera& camera, glm::dvec3 direction);
/// Arc-ball drag on the gizmo from `from` to `to` (Shoemake; points off the disk map to its rim).
glm::dvec3 rotateLightOnGizmo(const Camera& camera, glm::dvec3 direction, glm::dvec2 from,
                              glm::dvec2 to);

/// Keys 1/2/3 toggle the GI, L and O cues; the result is the mode with those cues. Returns
/// nullopt (and a reason) for a combination no mode has (no cue at all; O without GI).
std::optional<Mode> toggleCue(Mode mode, int cue, std::string* reason = nullptr);

/// Preview quality while interacting: half the image size (at least 1), twice the step; while
/// the key light moves also half the light scale (from 1/2 or finer).
RenderParams previewParams(const RenderParams& full, bool lightMoving = false);
/// Bilinear upscale (pixel centres aligned, clamp to edge), as the display texture does.
Image upscale(const Image& image, int width, int height);

} // namespace keylight::viewer
