#pragma once
// A saved view: every RenderParams field, the transfer function and the volume, as JSON (the
// viewer's Ctrl+S / Ctrl+O, `keylight view --view`, `keylight render --view`). Doubles round-trip
// bit-exactly (nlohmann writes the shortest text that reads back to the same double).
#include "common/params.h"

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace keylight {

/// What a view file holds.
struct ViewState {
    RenderParams params;
    std::string transferFunction; ///< built-in preset name or ParaView file (loadTransferFunction)
    std::string volume;           ///< volume file; empty: the built-in scene
};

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
