#pragma once
// Every parameter of the rendering model (METHOD.md), shared by the OpenCL renderer and the
// reference renderer. Defaults are METHOD's. Strings only at the command-line edge.
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace keylight {

/// The six render modes (M20).
enum class Mode { GI, GI_L, GI_O, GI_L_O, Local, RDRS10 };

/// Which factors of M20 a mode multiplies in.
struct Cues {
    bool lightVolume; ///< [P * L_lv]
    bool local;       ///< [L_local] (needs the gradient)
    bool object;      ///< [S] (needs the g volume)
    bool rdrs10;      ///< light volume built by M15 instead of M13
};
Cues cuesOf(Mode mode);
const char* modeName(Mode mode); ///< "GI", "GI+L", "GI+O", "GI+L+O", "LOCAL", "RDRS10"
std::optional<Mode> parseMode(const std::string& name); ///< accepts the names above, any case
const std::vector<Mode>& allModes();

/// Light propagation scheme of the light volume.
enum class Propagation {
    Scattering, ///< the paper's scattering-only sweep (M13, M14)
    RDRS10      ///< direct + scattered split of RDRS10 (M15)
};

/// Storage precision of the light volume and the g volume as the ray cast samples them
/// (docs/model.md "Storage precision"). Both are computed in float; Half and Byte are packed
/// copies. The reference renderer ignores it (double precision, the ground truth).
enum class Storage {
    Float, ///< 32-bit float (light: 16 B per cell, g: 4 B per voxel)
    Half,  ///< IEEE binary16 (light: 8 B, g: 2 B)
    Byte   ///< 8-bit unorm: light L_c / I_c, g over the volume's own [g_min, g_max] (4 B, 1 B)
};
const char* storageName(Storage storage);                     ///< "float", "half", "8bit"
std::optional<Storage> parseStorage(const std::string& name); ///< the names above, any case
const std::vector<Storage>& allStorages();

/// How the ray cast integrates the transfer function between samples.
enum class Integration {
    Riemann,       ///< one classified sample per step (M21)
    Preintegrated, ///< the segment between two samples, f linear in between (M24)
    /// the segment through the data at its midpoint: two pre-integrated halves, S per half; the
    /// ray's first segment from the box entry, its last to the box exit
    Split
};
/// "riemann", "preintegrated", "split"
const char* integrationName(Integration integration);
/// The names above in any case, and "split-box" (the name split had before it took the box's
/// ends, issue 12) for split.
std::optional<Integration> parseIntegration(const std::string& name);
const std::vector<Integration>& allIntegrations(); ///< in the order of the enum
const char* integrationChoices();                  ///< "riemann, preintegrated or split" (messages)
/// Segments through the data at their midpoints (two half-step tables).
inline bool isSplit(Integration i) {
    return i == Integration::Split;
}

/// World axis used as "up" by the orbit camera.
enum class UpAxis { PosX, NegX, PosY, NegY, PosZ, NegZ };
std::optional<UpAxis> parseUpAxis(const std::string& name); ///< "+x", "-y", "z", ...
const char* upAxisName(UpAxis axis);

/// Orbit camera around the volume centre (M22). See docs/model.md for the exact construction.
struct Camera {
    double azimuthDeg = 30.0;
    double elevationDeg = 20.0;
    double distance = 3.5; ///< in units of the bounding-sphere radius 0.5*|n*s|
    double fovDeg = 30.0;  ///< vertical field of view (orthographic: view height at distance)
    bool orthographic = false;
    UpAxis up = UpAxis::PosZ;
};

/// Directional key light (M9).
struct KeyLight {
    glm::dvec3 direction{-1.0, -1.0, -1.0}; ///< from the light into the scene; normalized on use
    glm::dvec3 intensity{1.0, 1.0, 1.0};
};

/// Light volume parameters (M10-M15).
struct LightVolumeParams {
    double scale = 1.0;    ///< resolution per axis relative to the data (1, 1/2, 1/4)
    double softness = 1.0; ///< sigma of M13: 1 full 3x3 binomial blur, 0 one tap
    double chroma = 0.5;   ///< chi of M14
    double rdrsBeta = 0.5; ///< beta of M15
    /// Blend the sweeps of the axes closest to the light so that the light volume does not pop
    /// where the dominant axis switches (docs/model.md "Axis blending"); false: one sweep (M11).
    bool axisBlend = true;
};

/// Fill light, Blinn-Phong with |N.l| (M18).
struct FillLight {
    double ka = 0.4;
    double kd = 0.6;
    double ks = 0.2;
    double shininess = 32.0;
    std::optional<glm::dvec3> position; ///< world position; default: the camera position
};

/// Everything a frame depends on besides the volume and the transfer function.
struct RenderParams {
    Mode mode = Mode::GI_L_O;
    Camera camera;
    int width = 512;
    int height = 512;
    double stepScale = 0.5; ///< ray step Delta = stepScale * Delta0 (M21)
    double c = 0.3;         ///< object-space factor (M8)
    double phaseG = 0.0;    ///< Henyey-Greenstein g (M19)
    glm::dvec3 background{1.0, 1.0, 1.0};
    double earlyTermination = 1e-3; ///< stop when T < this; 0 disables (M21)
    KeyLight keyLight;
    LightVolumeParams light;
    FillLight fill;
    Storage lightStorage = Storage::Float;          ///< how the ray cast stores the light volume
    Storage shapeStorage = Storage::Float;          ///< how the ray cast stores the g volume
    Integration integration = Integration::Riemann; ///< M21 or M24
};

/// The unit vector of a direction, robust to huge and tiny components (scaled by the largest
/// first); nullopt for a zero or non-finite vector. Both renderers interpret ω through this.
std::optional<glm::dvec3> unitDirection(glm::dvec3 direction);

/// Light volume grid size for a data grid and scale (docs/model.md): max(1, floor(n*r + 0.5)).
glm::ivec3 lightGridDims(glm::ivec3 dataDims, double scale);

} // namespace keylight
