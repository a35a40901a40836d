#pragma once
// Scripted input for `keylight view --script events.json`: the events a person would make, as a
// JSON array, expanded into the single actions the viewer replays one frame at a time.
//
//   {"type":"drag", "button":"left", "from":[x,y], "to":[x,y], "steps":5, "shift":false}
//   {"type":"light-drag", "from":[x,y], "to":[x,y], "steps":5}      (Shift+left-drag)
//   {"type":"gizmo-drag", "from":[x,y], "to":[x,y], "steps":5}      (gizmo coordinates, [-1,1])
//   {"type":"wheel", "notches":2}
//   {"type":"key", "key":"R", "ctrl":false}                          (S, R, 1, 2, 3, Ctrl+S/O)
//   {"type":"set", "param":"c", "value":0.1}                         (see kSettableParams)
//   {"type":"save-view", "path":"v.json"}, {"type":"load-view", "path":"v.json"}
//   {"type":"screenshot", "path":"shot.png"}
//   {"type":"tf-add", "at":[u, alpha]}                               (the transfer-function
//   {"type":"tf-move", "index":1, "to":[u, alpha], "steps":5}         editor: u in [0, 1] along
//   {"type":"tf-delete", "index":1}                                   its axis, which spans the
//   {"type":"tf-preset", "name":"Viridis (matplotlib)"}               window; a preset gives
//   {"type":"tf-window", "range":[lo, hi]}                            the colours only)
//   {"type":"tf-export", "path":"tf.json"}
//
// Image coordinates are pixels of the full-quality image, (0,0) at the top left. A drag of N
// steps is a press at `from`, N moves along the straight line to `to`, and a release.
#include <filesystem>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace keylight::viewer {

/// Parameters a "set" event may change (the names of the view file's keys).
extern const char* const kSettableParams[];

struct Action {
    enum class Kind {
        Press,
        Move,
        Release,
        Wheel,
        Key,
        Set,
        SaveView,
        LoadView,
        Screenshot,
        TfAdd,   ///< pos = (u, alpha)
        TfPress, ///< index: start dragging that opacity point
        TfMove,  ///< pos = (u, alpha)
        TfRelease,
        TfDelete, ///< index
        TfPreset, ///< name
        TfWindow, ///< pos = (lo, hi) in data values
        TfExport  ///< path
    };
    Kind kind = Kind::Key;
    glm::dvec2 pos{0.0};
    bool shift = false;    ///< Press: light drag instead of orbit
    bool gizmo = false;    ///< Press/Move: on the light gizmo, pos in gizmo coordinates
    double notches = 0;    ///< Wheel
    std::string key;       ///< Key: "S", "R", "1", "2", "3", "O"
    bool ctrl = false;     ///< Key
    std::string param;     ///< Set
    nlohmann::json value;  ///< Set
    std::string path;      ///< SaveView, LoadView, Screenshot, TfExport
    std::size_t index = 0; ///< TfPress, TfDelete
    std::string name;      ///< TfPreset
    double fraction = 1;   ///< TfMove: how far from where the drag started to pos
    std::string origin;    ///< "events.json event 3 (drag)", for messages
};

/// Reads and expands a script; InputError naming the file, the event index and the key.
std::vector<Action> loadScript(const std::filesystem::path& path);
std::vector<Action> parseScript(const nlohmann::json& events, const std::string& source);

} // namespace keylight::viewer
