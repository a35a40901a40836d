#include "common/view_state.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

namespace keylight {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "keylight-view";
constexpr int kVersion = 1;

json vec3(const glm::dvec3& v) {
    return json::array({v.x, v.y, v.z});
}

/// Reads one JSON object's members with messages naming the file and the dotted key; every member
/// must be consumed, so a misspelt key is an error rather than a silently ignored setting.
class ObjectReader {
public:
    ObjectReader(const json& obj, std::string source, std::string prefix)
        : obj_(obj), source_(std::move(source)), prefix_(std::move(prefix)) {
        if (!obj_.is_object())
            throw fail(prefix_.empty() ? "(top level)" : prefix_.substr(0, prefix_.size() - 1),
                       "expected a JSON object");
    }

    InputError fail(const std::string& key, const std::string& what) const {
        return InputError(source_ + ": key '" + key + "': " + what);
    }
    std::string key(const char* name) const { return prefix_ + name; }

    const json* find(const char* name) {
        const auto it = obj_.find(name);
        if (it == obj_.end())
            return nullptr;
        seen_.push_back(name);
        return &*it;
    }

    void number(const char* name, double& out, double lo, double hi) {
        if (const json* v = find(name))
            out = checkNumber(key(name), *v, lo, hi);
    }
    void integer(const char* name, int& out, int lo, int hi) {
        if (const json* v = find(name)) {
            const double d = checkNumber(key(name), *v, lo, hi);
            if (d != std::floor(d))
                throw fail(key(name), "expected an integer in [" + std::to_string(lo) + ", " +
                                          std::to_string(hi) + "]");
            out = int(d);
        }
    }
    void boolean(const char* name, bool& out) {
        if (const json* v = find(name)) {
            if (!v->is_boolean())
                throw fail(key(name), "expected true or false, got " + v->dump());
            out = v->get<bool>();
        }
    }
    void string(const char* name, std::string& out) {
        if (const json* v = find(name)) {
            if (!v->is_string())
                throw fail(key(name), "expected a string, got " + v->dump());
            out = v->get<std::string>();
        }
    }
    glm::dvec3 vector(const std::string& k, const json& v, double lo, double hi) const {
        if (!v.is_array() || v.size() != 3)
            throw fail(k, "expected an array of three numbers [x, y, z], got " + v.dump());
        return {checkNumber(k, v[0], lo, hi), checkNumber(k, v[1], lo, hi),
                checkNumber(k, v[2], lo, hi)};
    }
    void vector(const char* name, glm::dvec3& out, double lo, double hi) {
        if (const json* v = find(name))
            out = vector(key(name), *v, lo, hi);
    }

    /// Throws on the first member that no read consumed.
    void finish() const {
        for (const auto& [name, value] : obj_.items())
            if (std::find(seen_.begin(), seen_.end(), name) == seen_.end())
                throw fail(prefix_ + name, "unknown key (misspelt, or from a newer keylight?)");
    }

    const std::string& source() const { return source_; }

private:
    double checkNumber(const std::string& k, const json& v, double lo, double hi) const {
        std::ostringstream range;
        range << "expected a number in [" << lo << ", " << hi << "]";
        if (!v.is_number())
            throw fail(k, range.str() + ", got " + v.dump());
        const double d = v.get<double>();
        if (!std::isfinite(d) || d < lo || d > hi)
            throw fail(k, range.str() + ", got " + v.dump());
        return d;
    }

    const json& obj_;
    std::string source_;
    std::string prefix_;
    std::vector<std::string> seen_;
};

} // namespace

json viewToJson(const ViewState& state) {
    const RenderParams& p = state.params;
    json j;
    j["format"] = kFormat;
    j["version"] = kVersion;
    j["volume"] = state.volume;
    j["transfer_function"] = state.transferFunction;
    j["mode"] = modeName(p.mode);
    j["size"] = json::array({p.width, p.height});
    j["camera"] = {
        {"azimuth_deg", p.camera.azimuthDeg},    {"elevation_deg", p.camera.elevationDeg},
        {"distance", p.camera.distance},         {"fov_deg", p.camera.fovDeg},
        {"orthographic", p.camera.orthographic}, {"up", upAxisName(p.camera.up)}};
    j["step"] = p.stepScale;
    j["c"] = p.c;
    j["phase_g"] = p.phaseG;
    j["background"] = vec3(p.background);
    j["early_termination"] = p.earlyTermination;
    j["key_light"] = {{"direction", vec3(p.keyLight.direction)},
                      {"intensity", vec3(p.keyLight.intensity)}};
    j["light_volume"] = {{"scale", p.light.scale},
                         {"softness", p.light.softness},
                         {"chroma", p.light.chroma},
                         {"rdrs_beta", p.light.rdrsBeta},
                         {"axis_blend", p.light.axisBlend}};
    j["fill_light"] = {{"ka", p.fill.ka},
                       {"kd", p.fill.kd},
                       {"ks", p.fill.ks},
                       {"shininess", p.fill.shininess},
                       {"position", p.fill.position ? vec3(*p.fill.position) : json(nullptr)}};
    j["storage"] = {{"light", storageName(p.lightStorage)}, {"shape", storageName(p.shapeStorage)}};
    j["integration"] = integrationName(p.integration);
    if (state.orientation) {
        const ViewOrientation& o = *state.orientation;
        j["orientation"] = {
            {"space", o.space},
            {"index_to_world", json::array({vec3(o.indexToWorld[0]), vec3(o.indexToWorld[1]),
                                            vec3(o.indexToWorld[2])})},
            {"origin", vec3(o.origin)}};
    }
    return j;
}

ViewState viewFromJson(const json& j, const std::string& source) {
    ViewState state;
    RenderParams& p = state.params;
    ObjectReader top(j, source, "");

    std::string format = kFormat;
    top.string("format", format);
    if (format != kFormat)
        throw top.fail("format", std::string("expected \"") + kFormat + "\", got \"" + format +
                                     "\" (not a keylight view file)");
    int version = kVersion;
    top.integer("version", version, 1, 1 << 30);
    if (version != kVersion)
        throw top.fail("version", "this keylight reads view version " + std::to_string(kVersion) +
                                      ", the file has " + std::to_string(version));
    top.string("volume", state.volume);
    top.string("transfer_function", state.transferFunction);

    std::string mode = modeName(p.mode);
    top.string("mode", mode);
    if (auto m = parseMode(mode))
        p.mode = *m;
    else
        throw top.fail("mode",
                       "expected GI, GI+L, GI+O, GI+L+O, LOCAL or RDRS10, got \"" + mode + "\"");

    if (const json* size = top.find("size")) {
        if (!size->is_array() || size->size() != 2 || !(*size)[0].is_number_integer() ||
            !(*size)[1].is_number_integer() || (*size)[0].get<long long>() < 1 ||
            (*size)[1].get<long long>() < 1 || (*size)[0].get<long long>() > 16384 ||
            (*size)[1].get<long long>() > 16384)
            throw top.fail("size",
                           "expected [width, height], integers 1..16384, got " + size->dump());
        p.width = (*size)[0].get<int>();
        p.height = (*size)[1].get<int>();
    }

    if (const json* cam = top.find("camera")) {
        ObjectReader r(*cam, source, "camera.");
        r.number("azimuth_deg", p.camera.azimuthDeg, -1e6, 1e6);
        r.number("elevation_deg", p.camera.elevationDeg, -90.0, 90.0);
        r.number("distance", p.camera.distance, 1e-3, 1e6);
        r.number("fov_deg", p.camera.fovDeg, 0.1, 179.0);
        r.boolean("orthographic", p.camera.orthographic);
        std::string up = upAxisName(p.camera.up);
        r.string("up", up);
        if (auto axis = parseUpAxis(up))
            p.camera.up = *axis;
        else
            throw r.fail("camera.up", "expected +x, -x, +y, -y, +z or -z, got \"" + up + "\"");
        r.finish();
    }

    top.number("step", p.stepScale, 1.0 / 1024.0, 64.0);
    top.number("c", p.c, -100.0, 100.0);
    top.number("phase_g", p.phaseG, -0.99, 0.99);
    top.vector("background", p.background, 0.0, 1e6);
    top.number("early_termination", p.earlyTermination, 0.0, 1.0);
    std::string integration = integrationName(p.integration);
    top.string("integration", integration);
    if (auto i = parseIntegration(integration))
        p.integration = *i;
    else
        throw top.fail("integration", std::string("expected ") + integrationChoices() + ", got \"" +
                                          integration + "\"");

    if (const json* key = top.find("key_light")) {
        ObjectReader r(*key, source, "key_light.");
        r.vector("direction", p.keyLight.direction, -1e6, 1e6);
        if (!unitDirection(p.keyLight.direction))
            throw r.fail("key_light.direction", "the direction must not be zero");
        r.vector("intensity", p.keyLight.intensity, 0.0, 1e6);
        r.finish();
    }
    if (const json* lv = top.find("light_volume")) {
        ObjectReader r(*lv, source, "light_volume.");
        r.number("scale", p.light.scale, 1.0 / 64.0, 1.0);
        r.number("softness", p.light.softness, 0.0, 1.0);
        r.number("chroma", p.light.chroma, 0.0, 1.0);
        r.number("rdrs_beta", p.light.rdrsBeta, 0.0, 1.0);
        r.boolean("axis_blend", p.light.axisBlend);
        r.finish();
    }
    if (const json* fill = top.find("fill_light")) {
        ObjectReader r(*fill, source, "fill_light.");
        r.number("ka", p.fill.ka, 0.0, 100.0);
        r.number("kd", p.fill.kd, 0.0, 100.0);
        r.number("ks", p.fill.ks, 0.0, 100.0);
        r.number("shininess", p.fill.shininess, 0.0, 10000.0);
        if (const json* pos = r.find("position")) {
            if (pos->is_null())
                p.fill.position.reset();
            else
                p.fill.position = r.vector("fill_light.position", *pos, -1e12, 1e12);
        }
        r.finish();
    }
    if (const json* storage = top.find("storage")) {
        ObjectReader r(*storage, source, "storage.");
        for (const auto& [name, target] :
             {std::pair<const char*, Storage&>{"light", p.lightStorage},
              {"shape", p.shapeStorage}}) {
            std::string text = storageName(target);
            r.string(name, text);
            if (auto s = parseStorage(text))
                target = *s;
            else
                throw r.fail(r.key(name),
                             "expected \"float\", \"half\" or \"8bit\", got \"" + text + "\"");
        }
        r.finish();
    }
    if (const json* orient = top.find("orientation")) {
        ObjectReader r(*orient, source, "orientation.");
        ViewOrientation o;
        r.string("space", o.space);
        if (const json* m = r.find("index_to_world")) {
            if (!m->is_array() || m->size() != 3)
                throw r.fail("orientation.index_to_world",
                             "expected three unit vectors (the index axes), got " + m->dump());
            for (int k = 0; k < 3; ++k)
                o.indexToWorld[k] = r.vector("orientation.index_to_world", (*m)[k], -1.0, 1.0);
            const glm::dmat3 gram = glm::transpose(o.indexToWorld) * o.indexToWorld;
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    if (std::fabs(gram[a][b] - (a == b ? 1.0 : 0.0)) > 1e-6)
                        throw r.fail("orientation.index_to_world",
                                     "expected orthonormal axes, got " + m->dump());
        }
        r.vector("origin", o.origin, -1e300, 1e300);
        r.finish();
        state.orientation = o;
    }
    top.finish();
    return state;
}

ViewOrientation orientationOf(const Volume& volume) {
    return {volume.space, volume.orientation, volume.origin};
}

std::string orientationMismatch(const ViewState& view, const ViewOrientation& volume) {
    if (!view.orientation)
        return "";
    const ViewOrientation& saved = *view.orientation;
    double axes = 0.0;
    for (int k = 0; k < 3; ++k)
        axes = std::max(axes, glm::length(saved.indexToWorld[k] - volume.indexToWorld[k]));
    if (saved.space == volume.space && axes < 1e-9)
        return ""; // the origin only shifts the box, which the renderers centre (M1)
    const auto axesText = [](const glm::dmat3& m) {
        std::ostringstream t;
        t.precision(6);
        for (int k = 0; k < 3; ++k)
            t << (k ? " " : "") << "(" << m[k].x << "," << m[k].y << "," << m[k].z << ")";
        return t.str();
    };
    const auto spaceText = [](const std::string& s) {
        return s.empty() ? std::string("no named space") : s;
    };
    return "the view was saved with the volume's index axes along " + axesText(saved.indexToWorld) +
           " in " + spaceText(saved.space) + ", but it is now placed along " +
           axesText(volume.indexToWorld) + " in " + spaceText(volume.space) +
           ": the camera and lights are world space, so the image differs from the saved view";
}

void saveView(const std::filesystem::path& path, const ViewState& state) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out)
        throw InputError(path.string() + ": cannot open the view file for writing");
    out << viewToJson(state).dump(2) << "\n";
    out.close();
    if (!out)
        throw InputError(path.string() + ": writing the view file failed");
}

ViewState loadView(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(path.string() + ": cannot open the view file");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::exception& e) { // parse errors and numbers too large for a double
        throw InputError(path.string() + ": not valid JSON: " + e.what());
    }
    return viewFromJson(j, path.string());
}

} // namespace keylight
