#pragma once
// A saved view: every RenderParams field, the transfer function and the volume, as JSON (the
// viewer's Ctrl+S / Ctrl+O, `keylight view --view`, `keylight render --view`). Doubles round-trip
// bit-exactly (nlohmann writes the shortest text that reads back to the same double).
#include "common/params.h"
#include "common/volume.h"

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

namespace keylight {

/// Where the volume was in world space when the view was saved: the camera and the lights are
/// world space (docs/model.md "World space and orientation"), so a view is only the same view of
/// a volume placed the same way.
struct ViewOrientation {
    std::string space;            ///< Volume::space ("LPS", ...; empty: none given)
    glm::dmat3 indexToWorld{1.0}; ///< Volume::orientation, column k: index axis k
    glm::dvec3 origin{0.0};       ///< Volume::origin
};

/// What a view file holds.
struct ViewState {
    RenderParams params;
    std::string transferFunction; ///< built-in preset name or ParaView file (loadTransferFunction)
    std::string volume;           ///< volume file; empty: the built-in scene
    std::optional<ViewOrientation> orientation; ///< the volume's placement; absent: not recorded
};

/// The placement of a loaded volume, as a view records it.
ViewOrientation orientationOf(const Volume& volume);
/// Empty when the volume is placed as the view recorded it (or the view recorded nothing);
/// otherwise a one-line warning naming both placements.
std::string orientationMismatch(const ViewState& view, const ViewOrientation& current);

/// The view as a JSON object (format "keylight-view", version 1).
nlohmann::json viewToJson(const ViewState& state);
/// Parses a view; missing keys keep RenderParams' defaults. Throws InputError naming
/// sourceForMessages and the key ("camera.elevation_deg") on unknown keys, wrong types or values
/// outside the ranges `keylight render` accepts.
ViewState viewFromJson(const nlohmann::json& json, const std::string& sourceForMessages);

/// Writes the view (pretty-printed JSON); InputError naming the path if it cannot be written.
void saveView(const std::filesystem::path& path, const ViewState& state);
/// Reads a view file; InputError naming the path on I/O, JSON syntax or value errors.
ViewState loadView(const std::filesystem::path& path);

} // namespace keylight
