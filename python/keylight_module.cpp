// The Python module `keylight` (pybind11): numpy volumes in, float32 images out, through the same
// Renderer as `keylight render` and the same flag parsing (app/render_flags.h), so a keyword
// takes exactly the values, defaults and checks of its flag and gives the same numbers.
#include "app/cli_common.h"
#include "app/render_flags.h"
#include "common/error.h"
#include "common/image.h"
#include "common/params.h"
#include "common/scene.h"
#include "common/transfer_function.h"
#include "common/volume.h"
#include "common/volume_io.h"
#include "compare/image_diff.h"
#include "host/device.h"
#include "host/renderer.h"
#include "reference/reference_renderer.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <string>
#include <vector>

namespace py = pybind11;
using namespace keylight;

namespace {

// ---- Keyword values to the command line's text, so that the flag parser checks them.

std::string typeName(py::handle v) {
    return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>();
}

/// A number as the command line would spell it: integers in full, floats with 17 digits (which
/// the parser's stod reads back to the same double).
std::string numberText(py::handle v, const std::string& what) {
    if (PyBool_Check(v.ptr()) || PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()))
        throw py::type_error(what + ": expected a number, got " + typeName(v));
    if (PyIndex_Check(v.ptr()))
        return py::str(py::int_(py::reinterpret_borrow<py::object>(v))).cast<std::string>();
    const double d = PyFloat_AsDouble(v.ptr());
    if (d == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw py::type_error(what + ": expected a number, got " + typeName(v));
    }
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", d);
    return text;
}

/// A string as given, or a sequence of numbers joined by `separator` ("1,2,3", "640x480").
std::string sequenceText(py::handle v, const std::string& what, const char* separator) {
    if (PyUnicode_Check(v.ptr()))
        return v.cast<std::string>();
    if (!PySequence_Check(v.ptr()))
        throw py::type_error(what + ": expected a sequence of numbers or a string, got " +
                             typeName(v));
    std::string text;
    for (py::handle item : py::reinterpret_borrow<py::sequence>(v)) {
        if (!text.empty())
            text += separator;
        text += numberText(item, what);
    }
    return text;
}

/// A str or os.PathLike as a path; nullopt for anything else.
std::optional<std::string> pathText(py::handle v) {
    if (PyUnicode_Check(v.ptr()))
        return v.cast<std::string>();
    if (py::isinstance(v, py::module_::import("os").attr("PathLike"))) {
        const py::object path = py::module_::import("os").attr("fspath")(v);
        if (PyUnicode_Check(path.ptr()))
            return path.cast<std::string>();
    }
    return std::nullopt;
}

double numberValue(py::handle v, const std::string& what) {
    if (PyBool_Check(v.ptr()) || PyUnicode_Check(v.ptr()) || PyBytes_Check(v.ptr()))
        throw py::type_error(what + ": expected a number, got " + typeName(v));
    const double d = PyFloat_AsDouble(v.ptr());
    if (d == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw py::type_error(what + ": expected a number, got " + typeName(v));
    }
    return d;
}

bool boolValue(py::handle v, const std::string& what) {
    if (!PyBool_Check(v.ptr()))
        throw py::type_error(what + ": expected True or False, got " + typeName(v));
    return v.cast<bool>();
}

std::string stringValue(py::handle v, const std::string& what) {
    if (!PyUnicode_Check(v.ptr()))
        throw py::type_error(what + ": expected a string, got " + typeName(v));
    return v.cast<std::string>();
}

/// The flag parser names flags as the command line spells them ("--light-scale 2: ..."); in
/// Python they are keywords (light_scale).
std::string pythonMessage(const std::string& call, const std::string& message) {
    std::string out;
    for (std::size_t i = 0; i < message.size(); ++i) {
        const bool flag = message.compare(i, 2, "--") == 0 && i + 2 < message.size() &&
                          std::islower(static_cast<unsigned char>(message[i + 2])) &&
                          (i == 0 || !std::isalnum(static_cast<unsigned char>(message[i - 1])));
        if (!flag) {
            out += message[i];
            continue;
        }
        for (i += 2; i < message.size() &&
                     (std::islower(static_cast<unsigned char>(message[i])) || message[i] == '-');
             ++i)
            out += message[i] == '-' ? '_' : message[i];
        --i;
    }
    return call + ": " + out;
}

// ---- render() keywords: one per `keylight render` flag that sets a rendering parameter.

struct Keyword {
    const char* name;
    enum Kind { Text, Vector, Size, Number, Bool, OnOff } kind;
    std::string cli::ParamFlags::*text = nullptr;
    double cli::ParamFlags::*number = nullptr;
    bool cli::ParamFlags::*flag = nullptr;
};

using F = cli::ParamFlags;
const std::vector<Keyword>& renderKeywords() {
    static const std::vector<Keyword> keywords = {
        {"mode", Keyword::Text, &F::mode},
        {"light", Keyword::Vector, &F::light},
        {"light_intensity", Keyword::Vector, &F::lightIntensity},
        {"camera", Keyword::Vector, &F::camera},
        {"fov", Keyword::Number, nullptr, &F::fov},
        {"ortho", Keyword::Bool, nullptr, nullptr, &F::ortho},
        {"up", Keyword::Text, &F::up},
        {"size", Keyword::Size, &F::size},
        {"c", Keyword::Number, nullptr, &F::c},
        {"step", Keyword::Number, nullptr, &F::step},
        {"light_scale", Keyword::Number, nullptr, &F::lightScale},
        {"softness", Keyword::Number, nullptr, &F::softness},
        {"chroma", Keyword::Number, nullptr, &F::chroma},
        {"beta", Keyword::Number, nullptr, &F::beta},
        {"axis_blend", Keyword::OnOff, &F::axisBlend},
        {"phase_g", Keyword::Number, nullptr, &F::phaseG},
        {"ka", Keyword::Number, nullptr, &F::ka},
        {"kd", Keyword::Number, nullptr, &F::kd},
        {"ks", Keyword::Number, nullptr, &F::ks},
        {"shininess", Keyword::Number, nullptr, &F::shininess},
        {"fill_pos", Keyword::Vector, &F::fillPos},
        {"background", Keyword::Vector, &F::background},
        {"early_termination", Keyword::Number, nullptr, &F::earlyTermination},
        {"light_storage", Keyword::Text, &F::lightStorage},
        {"shape_storage", Keyword::Text, &F::shapeStorage},
        {"integration", Keyword::Text, &F::integration},
    };
    return keywords;
}

/// The renderer switches of `keylight render` (--no-skip, --no-lanes): keywords too.
struct Switches {
    bool noSkip = false;
    bool noLanes = false;
};

std::string keywordList() {
    std::string names;
    for (const Keyword& k : renderKeywords())
        names += std::string(names.empty() ? "" : ", ") + k.name;
    return names + ", no_skip, no_lanes";
}

void setKeyword(cli::ParamFlags& flags, Switches& switches, const std::string& name,
                py::handle value) {
    const std::string what = "render(" + name + "=...)";
    if (name == "no_skip") {
        switches.noSkip = boolValue(value, what);
        return;
    }
    if (name == "no_lanes") {
        switches.noLanes = boolValue(value, what);
        return;
    }
    for (const Keyword& k : renderKeywords()) {
        if (name != k.name)
            continue;
        switch (k.kind) {
        case Keyword::Text:
            flags.*k.text = stringValue(value, what);
            return;
        case Keyword::Vector:
            // fill_pos=None: the camera position, as without --fill-pos.
            flags.*k.text = value.is_none() && k.text == &F::fillPos
                                ? std::string()
                                : sequenceText(value, what, ",");
            return;
        case Keyword::Size:
            flags.*k.text = sequenceText(value, what, "x");
            return;
        case Keyword::Number:
            flags.*k.number = numberValue(value, what);
            return;
        case Keyword::Bool:
            flags.*k.flag = boolValue(value, what);
            return;
        case Keyword::OnOff:
            flags.*k.text = PyBool_Check(value.ptr()) ? (value.cast<bool>() ? "on" : "off")
                                                      : stringValue(value, what);
            return;
        }
    }
    throw py::type_error("render() got an unexpected keyword argument '" + name +
                         "'; expected one of: " + keywordList());
}

// ---- numpy arrays <-> volumes and images.

/// A [z, y, x] array of uint8, uint16, int16 or float32 as the voxels of a raw file.
RawVolume rawFromArray(py::handle object, glm::dvec3 spacing) {
    if (!py::isinstance<py::array>(object))
        throw py::type_error("volume: expected a numpy array indexed [z, y, x], got " +
                             typeName(object));
    auto array = py::reinterpret_borrow<py::array>(object);
    if (array.ndim() != 3) {
        std::string shape;
        for (py::ssize_t i = 0; i < array.ndim(); ++i)
            shape += (i ? ", " : "") + std::to_string(array.shape(i));
        throw py::value_error("volume: expected a 3-D array indexed [z, y, x], got " +
                              std::to_string(array.ndim()) + "-D with shape (" + shape + ")");
    }
    const py::dtype dtype = array.dtype();
    const char kind = dtype.kind();
    const py::ssize_t size = dtype.itemsize();
    std::optional<VoxelType> type;
    if (kind == 'u' && size == 1)
        type = VoxelType::UInt8;
    else if (kind == 'u' && size == 2)
        type = VoxelType::UInt16;
    else if (kind == 'i' && size == 2)
        type = VoxelType::Int16;
    else if (kind == 'f' && size == 4)
        type = VoxelType::Float32;
    if (!type)
        throw py::type_error("volume: dtype " + dtype.attr("name").cast<std::string>() +
                             " is not supported; expected uint8, uint16, int16 or float32 "
                             "(convert with volume.astype(numpy.float32))");
    for (int i = 0; i < 3; ++i)
        if (array.shape(i) < 1 || array.shape(i) > (1 << 20))
            throw py::value_error("volume: shape (" + std::to_string(array.shape(0)) + ", " +
                                  std::to_string(array.shape(1)) + ", " +
                                  std::to_string(array.shape(2)) +
                                  "): expected 1 to 1048576 voxels per axis");
    // Native byte order, C order (x fastest): a copy where the array is neither.
    if (!dtype.attr("isnative").cast<bool>())
        array = array.attr("astype")(dtype.attr("newbyteorder")("="));
    array = py::array::ensure(array, py::array::c_style);
    if (!array)
        throw py::error_already_set();
    RawVolume raw;
    raw.dims = {int(array.shape(2)), int(array.shape(1)), int(array.shape(0))};
    raw.spacing = spacing;
    raw.type = *type;
    raw.source = "volume array";
    raw.bytes.resize(raw.voxelCount() * voxelSize(raw.type));
    std::memcpy(raw.bytes.data(), array.data(), raw.bytes.size());
    return raw;
}

py::array arrayFromRaw(const RawVolume& raw) {
    const auto dtype = [&] {
        switch (raw.type) {
        case VoxelType::UInt8:
            return py::dtype::of<std::uint8_t>();
        case VoxelType::UInt16:
            return py::dtype::of<std::uint16_t>();
        case VoxelType::Int16:
            return py::dtype::of<std::int16_t>();
        case VoxelType::Float32:
            return py::dtype::of<float>();
        }
        return py::dtype::of<std::uint8_t>();
    }();
    py::array array(dtype, {raw.dims.z, raw.dims.y, raw.dims.x});
    std::memcpy(array.mutable_data(), raw.bytes.data(), raw.bytes.size());
    return array;
}

/// An (h, w, 3) float32 array that owns the image's pixels (row 0 the top, as Image).
py::array arrayFromImage(Image image) {
    auto* pixels = new std::vector<float>(std::move(image.rgb));
    py::capsule owner(pixels, [](void* p) { delete static_cast<std::vector<float>*>(p); });
    const auto w = py::ssize_t(image.width), h = py::ssize_t(image.height);
    const auto f = py::ssize_t(sizeof(float));
    return py::array_t<float>({h, w, py::ssize_t(3)}, {w * 3 * f, 3 * f, f}, pixels->data(), owner);
}

/// An (h, w, 3) float array, or a .png / .pfm path, as an Image.
Image imageFrom(py::handle object, const std::string& what) {
    if (const auto path = pathText(object))
        return readImage(*path);
    if (!py::isinstance<py::array>(object))
        throw py::type_error(what + ": expected an (h, w, 3) float array or an image path, got " +
                             typeName(object));
    auto array = py::reinterpret_borrow<py::array>(object);
    if (array.dtype().kind() != 'f')
        throw py::type_error(what + ": dtype " + array.dtype().attr("name").cast<std::string>() +
                             " is not supported; expected a float array (linear RGB)");
    if (array.ndim() != 3 || array.shape(2) != 3 || array.shape(0) < 1 || array.shape(1) < 1)
        throw py::value_error(what + ": expected an array of shape (h, w, 3)");
    auto pixels = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
    if (!pixels)
        throw py::error_already_set();
    Image image(int(array.shape(1)), int(array.shape(0)));
    std::memcpy(image.rgb.data(), pixels.data(), image.rgb.size() * sizeof(float));
    for (float v : image.rgb)
        if (!std::isfinite(v))
            throw py::value_error(what + ": the image has a non-finite value");
    return image;
}

// ---- Transfer functions: a preset name or file, or (RGB points, opacity points).

void appendPoints(nlohmann::json& out, py::handle points, std::size_t width,
                  const std::string& what) {
    if (!PySequence_Check(points.ptr()) || PyUnicode_Check(points.ptr()))
        throw py::type_error(what + ": expected a sequence of points");
    for (py::handle item : py::reinterpret_borrow<py::sequence>(points)) {
        if (PySequence_Check(item.ptr()) && !PyUnicode_Check(item.ptr())) {
            const auto point = py::reinterpret_borrow<py::sequence>(item);
            // Opacity points may leave out ParaView's midpoint and sharpness.
            const bool shortOpacity =
                width == 4 && point.size() == 2 && what.find("opacity") != std::string::npos;
            if (point.size() != width && !shortOpacity)
                throw py::value_error(what + ": a point has " + std::to_string(point.size()) +
                                      " numbers; expected " + std::to_string(width));
            for (py::handle v : point)
                out.push_back(numberValue(v, what));
            if (shortOpacity) {
                out.push_back(0.5);
                out.push_back(0.0);
            }
        } else {
            out.push_back(numberValue(item, what)); // flat, as ParaView's own lists
        }
    }
}

TransferFunction transferFunctionFrom(py::handle tf, const std::string& tfName) {
    if (const auto path = pathText(tf))
        return cli::chooseTransferFunction(*path, tfName, "");
    if (!PySequence_Check(tf.ptr()) || py::len(tf) != 2)
        throw py::type_error("tf: expected a preset name, a ParaView preset path, or a pair "
                             "(rgb_points, opacity_points), got " +
                             typeName(tf));
    const auto pair = py::reinterpret_borrow<py::sequence>(tf);
    nlohmann::json preset = {{"Name", "tf"},
                             {"RGBPoints", nlohmann::json::array()},
                             {"Points", nlohmann::json::array()}};
    appendPoints(preset["RGBPoints"], pair[0], 4, "tf rgb_points (x, r, g, b)");
    appendPoints(preset["Points"], pair[1], 4, "tf opacity_points (x, alpha)");
    return parseParaViewTransferFunction(preset.dump(), "tf");
}

// ---- The Renderer.

class PyRenderer {
public:
    PyRenderer(py::object volume, py::object spacing, py::object tf, py::object window,
               py::object device, const std::string& tfName, const std::string& sampling,
               const std::string& backend, int threads)
        : backend_(backend), threads_(threads) {
        if (backend != "opencl" && backend != "reference")
            throw py::value_error("Renderer(backend='" + backend +
                                  "'): expected 'opencl' or 'reference'");
        if (threads < 0)
            throw py::value_error("Renderer(threads=" + std::to_string(threads) +
                                  "): expected 0 (all) or more");
        cli::DeviceFlags deviceFlags;
        deviceFlags.sampling = sampling;
        if (sampling != "auto" && sampling != "image" && sampling != "buffer")
            throw py::value_error("Renderer(sampling='" + sampling +
                                  "'): expected 'auto', 'image' or 'buffer'");
        if (!device.is_none())
            deviceFlags.device = PyUnicode_Check(device.ptr()) ? device.cast<std::string>()
                                                               : numberText(device, "device");
        glm::dvec3 s;
        std::optional<glm::dvec2> w;
        try {
            s = cli::parseSpacing("spacing", sequenceText(spacing, "spacing", ","));
            if (!window.is_none())
                w = cli::parseWindow("window", sequenceText(window, "window", ","));
        } catch (const InputError& e) {
            throw py::value_error(pythonMessage("Renderer()", e.what()));
        }
        const RawVolume raw = rawFromArray(volume, s);
        const TransferFunction transfer = transferFunctionFrom(tf, tfName);
        py::gil_scoped_release release;
        volume_ = normalize(raw, w);
        if (backend_ == "reference") {
            tf_ = transfer;
            return;
        }
        try {
            ctx_ = openContext(deviceFlags.device, deviceFlags.samplingPath());
        } catch (const InputError& e) {
            throw InputError(pythonMessage("Renderer()", e.what()));
        }
        // As keylight render: uint8 / uint16 / int16 go to buffer devices as stored
        // (host/device_data.h), so both give the same numbers.
        renderer_ = std::make_unique<Renderer>(ctx_, volume_, raw, transfer);
        std::vector<float>().swap(volume_.f); // on the device now; the reference backend keeps it
    }

    py::array render(const py::kwargs& kwargs) {
        cli::ParamFlags flags; // the command line's defaults
        Switches switches;
        for (auto [key, value] : kwargs)
            setKeyword(flags, switches, key.cast<std::string>(), value);
        RenderParams params;
        try {
            params = cli::makeParams(flags, RenderParams{}, [](const char*) { return true; });
        } catch (const InputError& e) {
            throw py::value_error(pythonMessage("render()", e.what()));
        }
        Image image;
        {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_); // one frame at a time per Renderer
            if (renderer_) {
                renderer_->setEmptySpaceSkipping(!switches.noSkip);
                renderer_->setLaneSweep(!switches.noLanes);
                renderer_->setLaneRaycast(!switches.noLanes);
                image = renderer_->render(params);
            } else {
                image = reference::render(volume_, tf_, params, threads_);
            }
        }
        for (float v : image.rgb)
            KEYLIGHT_CHECK(std::isfinite(v), "the rendered image has a non-finite pixel");
        return arrayFromImage(std::move(image));
    }

    void setTransferFunction(py::handle tf, const std::string& tfName) {
        const TransferFunction transfer = transferFunctionFrom(tf, tfName);
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(mutex_);
        if (renderer_)
            renderer_->setTransferFunction(transfer);
        else
            tf_ = transfer;
    }

    /// Per-kernel enqueues and times, transfers and program builds since the last reset.
    py::dict stats() {
        std::map<std::string, KernelStat> kernelStats;
        std::uint64_t uploads = 0, uploadBytes = 0, downloads = 0;
        std::size_t builds = 0;
        if (ctx_) {
            // Copied under the lock: another thread may be rendering with this Renderer.
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            ctx_->finish();
            kernelStats = ctx_->kernelStats();
            uploads = ctx_->uploads();
            uploadBytes = ctx_->uploadBytes();
            downloads = ctx_->downloads();
            builds = ctx_->programs().builds();
        }
        py::dict out, kernels;
        for (const auto& [name, stat] : kernelStats) {
            py::dict k;
            k["enqueues"] = stat.enqueues;
            k["ms"] = stat.totalMs;
            k["step"] = stat.step;
            kernels[py::str(name)] = k;
        }
        out["kernels"] = kernels;
        out["uploads"] = uploads;
        out["upload_bytes"] = uploadBytes;
        out["downloads"] = downloads;
        out["programs_built"] = builds;
        return out;
    }

    void resetStats() {
        if (!ctx_)
            return;
        py::gil_scoped_release release;
        std::lock_guard<std::mutex> lock(mutex_);
        ctx_->finish();
        ctx_->resetStats();
    }

    py::dict volumeBytes() {
        Renderer::VolumeBytes b;
        if (renderer_) {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(mutex_);
            b = renderer_->volumeBytes();
        }
        py::dict out;
        out["shape_sampled"] = b.shapeSampled;
        out["shape_float"] = b.shapeFloat;
        out["light_sampled"] = b.lightSampled;
        out["light_float"] = b.lightFloat;
        return out;
    }

    py::dict device() const {
        py::dict out;
        out["backend"] = backend_;
        if (ctx_) {
            out["name"] = ctx_->info().deviceName;
            out["platform"] = ctx_->info().platformName;
            out["index"] = ctx_->info().globalIndex;
            out["sampling"] = ctx_->usesImages() ? "image" : "buffer";
        }
        return out;
    }

    py::tuple window() const { return py::make_tuple(volume_.windowLo, volume_.windowHi); }
    py::tuple shape() const {
        return py::make_tuple(volume_.dims.z, volume_.dims.y, volume_.dims.x);
    }
    py::tuple spacing() const {
        return py::make_tuple(volume_.spacing.x, volume_.spacing.y, volume_.spacing.z);
    }

private:
    std::string backend_;
    int threads_ = 0;
    Volume volume_;
    TransferFunction tf_; ///< reference backend (it evaluates the function itself)
    std::shared_ptr<ClContext> ctx_;
    std::unique_ptr<Renderer> renderer_;
    std::mutex mutex_;
};

py::tuple readVolumePy(py::object pathObject, py::object dims, const std::string& type,
                       py::object spacing, bool bigEndian) {
    const auto path = pathText(pathObject);
    if (!path)
        throw py::type_error("read_volume(path): expected a str or os.PathLike, got " +
                             typeName(pathObject));
    std::optional<RawLayout> layout;
    try {
        layout = cli::parseRawLayout(
            dims.is_none() ? "" : sequenceText(dims, "dims", ","), type,
            spacing.is_none() ? "1,1,1" : sequenceText(spacing, "spacing", ","), bigEndian);
    } catch (const InputError& e) {
        throw py::value_error(pythonMessage("read_volume()", e.what()));
    }
    RawVolume raw;
    {
        py::gil_scoped_release release;
        raw = readVolume(*path, layout);
    }
    return py::make_tuple(arrayFromRaw(raw),
                          py::make_tuple(raw.spacing.x, raw.spacing.y, raw.spacing.z));
}

py::object diffPy(py::object a, py::object b, double threshold) {
    if (!std::isfinite(threshold) || threshold < 0)
        throw py::value_error("diff(threshold=...): expected a finite number >= 0");
    const Image ia = imageFrom(a, "diff(a)"), ib = imageFrom(b, "diff(b)");
    DiffMetrics m;
    try {
        m = compareImages(ia, ib, threshold);
    } catch (const InputError& e) {
        throw py::value_error(std::string("diff(): ") + e.what());
    }
    // The same JSON as `keylight diff`, as a dict.
    return py::module_::import("json").attr("loads")(metricsToJson(m));
}

py::list devicesPy(const std::string& spec) {
    py::list out;
    const auto devices = listDevices();
    if (devices.empty())
        return out;
    const DeviceInfo chosen = chooseDevice(spec);
    for (const auto& d : devices) {
        py::dict e;
        e["index"] = d.globalIndex;
        e["platform_index"] = d.platformIndex;
        e["device_index"] = d.deviceIndex;
        e["name"] = d.deviceName;
        e["platform"] = d.platformName;
        e["gpu"] = d.isGpu;
        e["images"] = d.imageSupport;
        e["global_mem_bytes"] = d.globalMemBytes;
        e["max_alloc_bytes"] = d.maxAllocBytes;
        e["chosen"] = d.globalIndex == chosen.globalIndex;
        out.append(e);
    }
    return out;
}

py::tuple scenePy(int n) {
    if (n < 8 || n > 1024)
        throw py::value_error("scene(n=" + std::to_string(n) +
                              "): expected 8..1024 voxels per axis");
    Volume v;
    {
        py::gil_scoped_release release;
        v = makeBuiltinScene(n);
    }
    py::array_t<float> array({v.dims.z, v.dims.y, v.dims.x});
    std::memcpy(array.mutable_data(), v.f.data(), v.f.size() * sizeof(float));
    return py::make_tuple(array, py::make_tuple(v.spacing.x, v.spacing.y, v.spacing.z));
}

} // namespace

PYBIND11_MODULE(keylight, m) {
    m.doc() = "keylight: volume rendering with a key light (soft global illumination), a fill "
              "light and an object-space cue (Zheng, Zhang and Qin, PG 2016)";
    m.attr("__version__") = KEYLIGHT_VERSION;
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p)
                std::rethrow_exception(p);
        } catch (const InputError& e) {
            PyErr_SetString(PyExc_ValueError, e.what());
        } catch (const Error& e) {
            PyErr_SetString(PyExc_RuntimeError, e.what());
        }
    });

    py::list names;
    for (const Keyword& k : renderKeywords())
        names.append(k.name);
    names.append("no_skip");
    names.append("no_lanes");
    m.attr("RENDER_KEYWORDS") = py::tuple(names);

    py::class_<PyRenderer>(m, "Renderer", R"(A volume on the device, rendered again and again.

Renderer(volume, spacing=(1, 1, 1), tf="ct-bone", window=None, device=None, *,
         tf_name=None, sampling="auto", backend="opencl", threads=0)

volume: numpy array indexed [z, y, x] (C order, x fastest) of uint8, uint16, int16 or
float32; other layouts are copied. spacing: voxel size in x, y, z order. tf: a built-in
preset name, a ParaView preset JSON path, or (rgb_points, opacity_points) with points
(x, r, g, b) and (x, alpha) in data values. window: (lo, hi) data values mapped to [0, 1]
(default: uint8 0..255, else the data's min..max). device: index, "platform:device" or part
of a name (default: $KEYLIGHT_DEVICE, else the first GPU, else the CPU). backend "reference"
renders with the double-precision CPU reference renderer instead.)")
        .def(py::init<py::object, py::object, py::object, py::object, py::object,
                      const std::string&, const std::string&, const std::string&, int>(),
             py::arg("volume"), py::arg("spacing") = py::make_tuple(1.0, 1.0, 1.0),
             py::arg("tf") = "ct-bone", py::arg("window") = py::none(),
             py::arg("device") = py::none(), py::kw_only(), py::arg("tf_name") = "",
             py::arg("sampling") = "auto", py::arg("backend") = "opencl", py::arg("threads") = 0)
        .def("render", &PyRenderer::render,
             R"(Renders a frame: float32 array (h, w, 3), linear RGB, row 0 the top.

Keywords are `keylight render`'s flags in snake_case with the same defaults and checks:
mode="GI+L+O", size=(w, h), camera=(az, el, dist), light=(x, y, z), up="+z", c=0.3, ...
(keylight.RENDER_KEYWORDS lists them). Only what changed since the last frame is
recomputed; the GIL is released while rendering.)")
        .def("set_transfer_function", &PyRenderer::setTransferFunction, py::arg("tf"),
             py::arg("tf_name") = "",
             "New transfer function (as Renderer's tf): the light volume is rebuilt on the next "
             "frame that needs it.")
        .def("stats", &PyRenderer::stats,
             "Kernel enqueues and times ({'kernels': {name: {'enqueues', 'ms', 'step'}}, "
             "'uploads', 'upload_bytes', 'downloads', 'programs_built'}) since the last reset; "
             "`keylight render --profile` prints the same.")
        .def("reset_stats", &PyRenderer::resetStats)
        .def("volume_bytes", &PyRenderer::volumeBytes,
             "Device bytes of the computed g and light volumes (sampled and float copies).")
        .def_property_readonly("device", &PyRenderer::device)
        .def_property_readonly("window", &PyRenderer::window,
                               "The data window (lo, hi) mapped to [0, 1].")
        .def_property_readonly("shape", &PyRenderer::shape)
        .def_property_readonly("spacing", &PyRenderer::spacing);

    m.def(
        "read_volume", &readVolumePy, py::arg("path"), py::kw_only(), py::arg("dims") = py::none(),
        py::arg("type") = "", py::arg("spacing") = py::none(), py::arg("big_endian") = false,
        R"(Reads .nrrd, .nhdr, .mhd, .mha (or raw with dims=(x, y, z), type=...): (array, spacing).

The array is indexed [z, y, x] in the file's voxel type; spacing is (sx, sy, sz).)");
    m.def("diff", &diffPy, py::arg("a"), py::arg("b"), py::arg("threshold") = 1.0 / 255.0,
          "Compares two (h, w, 3) float images (or .png / .pfm paths): the metrics of "
          "`keylight diff` as a dict.");
    m.def("devices", &devicesPy, py::arg("device") = "",
          "The OpenCL devices, as `keylight devices` lists them; 'chosen' marks the one a "
          "Renderer with this device spec would use.");
    m.def("scene", &scenePy, py::arg("n") = 160,
          "The built-in scene at n^3 voxels: (float32 array in [0, 1], spacing). Render it with "
          "tf='scene', window=(0, 1) as `keylight render` does without a volume.");
}
