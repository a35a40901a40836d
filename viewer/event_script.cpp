#include "viewer/event_script.h"

#include "common/error.h"

#include <cmath>
#include <cstring>
#include <fstream>

namespace keylight::viewer {

const char* const kSettableParams[] = {
    "mode",   "c",          "ka",          "kd",   "ks",      "shininess",  "softness",
    "chroma", "axis_blend", "light_scale", "step", "phase_g", "background", "transfer_function",
    nullptr};

namespace {

using nlohmann::json;

struct EventReader {
    const json& e;
    std::string where;

    InputError fail(const std::string& key, const std::string& what) const {
        return InputError(where + ": key '" + key + "': " + what);
    }
    const json& need(const char* key) const {
        auto it = e.find(key);
        if (it == e.end())
            throw fail(key, "missing");
        return *it;
    }
    glm::dvec2 point(const char* key) const {
        const json& v = need(key);
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
            !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
            throw fail(key, "expected [x, y] (two numbers), got " + v.dump());
        return {v[0].get<double>(), v[1].get<double>()};
    }
    std::string text(const char* key) const {
        const json& v = need(key);
        if (!v.is_string())
            throw fail(key, "expected a string, got " + v.dump());
        return v.get<std::string>();
    }
    bool flag(const char* key) const {
        auto it = e.find(key);
        if (it == e.end())
            return false;
        if (!it->is_boolean())
            throw fail(key, "expected true or false, got " + it->dump());
        return it->get<bool>();
    }
    std::size_t index() const {
        const json& v = need("index");
        if (!v.is_number_integer() || v.get<long long>() < 0)
            throw fail("index", "expected a point index (an integer >= 0), got " + v.dump());
        return std::size_t(v.get<long long>());
    }
    /// [u, alpha] on the transfer-function editor, both in [0, 1].
    glm::dvec2 tfPoint(const char* key) const {
        const glm::dvec2 p = point(key);
        if (p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0)
            throw fail(key, "expected [u, alpha] with both in [0, 1], got " + need(key).dump());
        return p;
    }
    int steps() const {
        auto it = e.find("steps");
        if (it == e.end())
            return 1;
        if (!it->is_number_integer() || it->get<long long>() < 1 || it->get<long long>() > 10000)
            throw fail("steps", "expected an integer 1..10000, got " + it->dump());
        return it->get<int>();
    }
};

void addDrag(std::vector<Action>& out, const EventReader& r, bool shift, bool gizmo) {
    const glm::dvec2 from = r.point("from"), to = r.point("to");
    const int n = r.steps();
    Action a;
    a.origin = r.where;
    a.shift = shift;
    a.gizmo = gizmo;
    a.kind = Action::Kind::Press;
    a.pos = from;
    out.push_back(a);
    a.kind = Action::Kind::Move;
    for (int i = 1; i <= n; ++i) {
        a.pos = from + (to - from) * (double(i) / n);
        out.push_back(a);
    }
    a.kind = Action::Kind::Release;
    out.push_back(a);
}

} // namespace

std::vector<Action> parseScript(const json& events, const std::string& source) {
    if (!events.is_array())
        throw InputError(source + ": expected a JSON array of events");
    std::vector<Action> out;
    for (std::size_t i = 0; i < events.size(); ++i) {
        const json& e = events[i];
        std::string where = source + " event " + std::to_string(i);
        if (!e.is_object() || !e.contains("type") || !e["type"].is_string())
            throw InputError(where + ": expected an object with a string \"type\"");
        const std::string type = e["type"].get<std::string>();
        where += " (" + type + ")";
        EventReader r{e, where};
        Action a;
        a.origin = where;
        if (type == "drag") {
            const std::string button = e.contains("button") ? r.text("button") : "left";
            if (button != "left")
                throw r.fail("button", "only \"left\" drags do anything (orbit; with "
                                       "\"shift\": true the light), got \"" +
                                           button + "\"");
            addDrag(out, r, r.flag("shift"), false);
        } else if (type == "light-drag") {
            addDrag(out, r, true, false);
        } else if (type == "gizmo-drag") {
            addDrag(out, r, false, true);
        } else if (type == "wheel") {
            const json& n = r.need("notches");
            if (!n.is_number() || !std::isfinite(n.get<double>()))
                throw r.fail("notches", "expected a number, got " + n.dump());
            a.kind = Action::Kind::Wheel;
            a.notches = n.get<double>();
            out.push_back(a);
        } else if (type == "key") {
            a.kind = Action::Kind::Key;
            a.key = r.text("key");
            a.ctrl = r.flag("ctrl");
            for (auto& ch : a.key)
                ch = char(std::toupper(static_cast<unsigned char>(ch)));
            const bool known = a.ctrl ? (a.key == "S" || a.key == "O")
                                      : (a.key == "S" || a.key == "R" || a.key == "1" ||
                                         a.key == "2" || a.key == "3");
            if (!known)
                throw r.fail("key", "expected S, R, 1, 2, 3 (or S, O with \"ctrl\": true), got \"" +
                                        a.key + "\"");
            out.push_back(a);
        } else if (type == "set") {
            a.kind = Action::Kind::Set;
            a.param = r.text("param");
            bool known = false;
            for (const char* const* p = kSettableParams; *p; ++p)
                known = known || a.param == *p;
            if (!known) {
                std::string names;
                for (const char* const* p = kSettableParams; *p; ++p)
                    names += std::string(names.empty() ? "" : ", ") + *p;
                throw r.fail("param", "expected one of " + names + ", got \"" + a.param + "\"");
            }
            a.value = r.need("value");
            out.push_back(a);
        } else if (type == "save-view" || type == "load-view" || type == "screenshot") {
            a.kind = type == "save-view"   ? Action::Kind::SaveView
                     : type == "load-view" ? Action::Kind::LoadView
                                           : Action::Kind::Screenshot;
            a.path = r.text("path");
            out.push_back(a);
        } else if (type == "tf-add") {
            a.kind = Action::Kind::TfAdd;
            a.pos = r.tfPoint("at");
            out.push_back(a);
        } else if (type == "tf-move") {
            const glm::dvec2 to = r.tfPoint("to");
            const int n = r.steps();
            a.kind = Action::Kind::TfPress;
            a.index = r.index();
            out.push_back(a);
            a.kind = Action::Kind::TfMove;
            // The start is wherever the point is when the drag runs: steps interpolate from it.
            for (int k = 1; k <= n; ++k) {
                a.pos = to;
                a.fraction = double(k) / n;
                out.push_back(a);
            }
            a.kind = Action::Kind::TfRelease;
            out.push_back(a);
        } else if (type == "tf-delete") {
            a.kind = Action::Kind::TfDelete;
            a.index = r.index();
            out.push_back(a);
        } else if (type == "tf-preset") {
            a.kind = Action::Kind::TfPreset;
            a.name = r.text("name");
            out.push_back(a);
        } else if (type == "tf-window") {
            a.kind = Action::Kind::TfWindow;
            a.pos = r.point("range");
            if (!(a.pos.x < a.pos.y))
                throw r.fail("range", "expected [lo, hi] with lo < hi, got " + e["range"].dump());
            out.push_back(a);
        } else if (type == "tf-export") {
            a.kind = Action::Kind::TfExport;
            a.path = r.text("path");
            out.push_back(a);
        } else {
            throw InputError(where + ": unknown type; expected drag, light-drag, gizmo-drag, "
                                     "wheel, key, set, save-view, load-view, screenshot, tf-add, "
                                     "tf-move, tf-delete, tf-preset, tf-window or tf-export");
        }
    }
    return out;
}

std::vector<Action> loadScript(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path.string() + ": cannot open the event script");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw InputError(path.string() + ": not valid JSON: " + e.what());
    }
    return parseScript(j, path.string());
}

} // namespace keylight::viewer
