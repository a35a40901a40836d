#include "viewer/viewer.h"

#include "common/error.h"
#include "common/image.h"
#include "common/transfer_function.h"
#include "viewer/event_script.h"
#include "viewer/render_worker.h"
#include "viewer/tf_editor.h"
#include "viewer/view_controls.h"

#include <GLFW/glfw3.h>
#include <algorithm>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <imgui.h>
#include <imgui_stdlib.h>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

namespace keylight::viewer {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr float kPanelWidth = 340.0f;
constexpr int kMinWindowHeight = 720;
/// A drag that has not moved for this long refines to full quality while the button is held.
constexpr double kRefineAfterStillSeconds = 0.4;

std::string glfwLastError;

void onGlfwError(int code, const char* description) {
    glfwLastError = description ? description : "unknown GLFW error " + std::to_string(code);
}

double seconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

/// Identity of a frame's inputs: two requests with the same key render the same image.
std::string paramsKey(const RenderParams& p) {
    return viewToJson(ViewState{p, "", ""}).dump();
}

json kernelsJson(const std::map<std::string, KernelStat>& stats) {
    json j = json::object();
    for (const auto& [name, s] : stats)
        j[name] = {{"enqueues", s.enqueues}, {"ms", s.totalMs}};
    return j;
}

std::map<std::string, KernelStat> minus(std::map<std::string, KernelStat> a,
                                        const std::map<std::string, KernelStat>& b) {
    std::map<std::string, KernelStat> d;
    for (auto [name, s] : a) {
        if (auto it = b.find(name); it != b.end()) {
            s.enqueues -= it->second.enqueues;
            s.totalMs -= it->second.totalMs;
        }
        if (s.enqueues > 0)
            d[name] = s;
    }
    return d;
}

/// GLFW window and Dear ImGui context, torn down in reverse order.
class Window {
public:
    Window(int width, int height, const std::string& title) {
        glfwSetErrorCallback(onGlfwError);
        if (!glfwInit())
            throw Error("keylight view needs a display, and GLFW could not open one (" +
                        glfwLastError +
                        "). Run it on a desktop, or headless as `xvfb-run -a keylight view "
                        "... --script events.json --screenshot out.png`");
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 0);
        window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
        if (!window_) {
            glfwTerminate();
            throw Error("keylight view: cannot create an OpenGL 3.0 window (" + glfwLastError +
                        "); is an OpenGL driver installed (libgl1-mesa-dri)?");
        }
        glfwMakeContextCurrent(window_);
        glfwSwapInterval(1);
        IMGUI_CHECKVERSION();
        ImGui::CreateContext();
        ImGui::GetIO().IniFilename = nullptr; // no imgui.ini next to the user's files
        ImGui::StyleColorsDark();
        ImGui_ImplGlfw_InitForOpenGL(window_, true);
        ImGui_ImplOpenGL3_Init("#version 130");
        glGenTextures(1, &texture_);
        glBindTexture(GL_TEXTURE_2D, texture_);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    }
    ~Window() {
        glDeleteTextures(1, &texture_);
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
        glfwDestroyWindow(window_);
        glfwTerminate();
    }
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    GLFWwindow* handle() const { return window_; }
    ImTextureID texture() const { return reinterpret_cast<ImTextureID>(std::intptr_t(texture_)); }

    /// Uploads a float RGB image, clamped to [0, 1] and rounded to 8 bits as the PNG writer does.
    void upload(const Image& image) {
        pixels_.resize(std::size_t(image.width) * image.height * 4);
        for (std::size_t i = 0, n = std::size_t(image.width) * image.height; i < n; ++i) {
            for (int k = 0; k < 3; ++k)
                pixels_[i * 4 + k] = static_cast<unsigned char>(
                    std::lround(std::clamp(image.rgb[i * 3 + k], 0.0f, 1.0f) * 255.0f));
            pixels_[i * 4 + 3] = 255;
        }
        glBindTexture(GL_TEXTURE_2D, texture_);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, pixels_.data());
    }

    /// The window's back buffer (the UI as drawn, before the swap).
    Image readBack() const {
        int w, h;
        glfwGetFramebufferSize(window_, &w, &h);
        std::vector<unsigned char> px(std::size_t(w) * h * 4);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
        Image img(w, h);
        for (int y = 0; y < h; ++y) // GL rows start at the bottom
            for (int x = 0; x < w; ++x)
                for (int k = 0; k < 3; ++k)
                    img.pixel(x, y)[k] = px[(std::size_t(h - 1 - y) * w + x) * 4 + k] / 255.0f;
        return img;
    }

private:
    GLFWwindow* window_ = nullptr;
    GLuint texture_ = 0;
    std::vector<unsigned char> pixels_;
};

class ViewerApp {
public:
    ViewerApp(const ViewerOptions& options, Window& window)
        : o_(options), window_(window), worker_(options.device, options.sampling),
          state_(options.initial), home_(options.initial.params), viewFile_(options.viewFile) {
        if (!o_.script.empty())
            script_ = loadScript(o_.script);
        scripted_ = !o_.script.empty() || !o_.screenshot.empty();
        tfFile_ = fs::exists(state_.transferFunction) ? state_.transferFunction : "";
        colorMaps_ = builtinTransferFunctionNames();
        builtinCount_ = colorMaps_.size();
        for (const auto& tf : paraViewPresets())
            colorMaps_.push_back(tf.name);
        startLoad(state_.volume, loadTf(state_.transferFunction, state_.volume));
    }

    int run() {
        while (!glfwWindowShouldClose(window_.handle())) {
            if (scripted_)
                glfwPollEvents();
            else
                glfwWaitEventsTimeout(1.0 / 30.0);
            status_ = worker_.status();
            if (status_.ready && status_.loads != editorLoads_) {
                editorLoads_ = status_.loads;
                editor_.reset(currentTf_, status_.window);
                tfEdited_ = false;
            }
            if (!status_.error.empty() && scripted_)
                throw Error("keylight view: " + status_.error);
            takeFrame();
            const bool done = scripted_ && stepScript();

            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            drawPanel();
            drawImage();
            if (!scripted_) {
                handleMouse();
                handleKeys();
            }
            updateRequest();
            ImGui::Render();
            int w, h;
            glfwGetFramebufferSize(window_.handle(), &w, &h);
            glViewport(0, 0, w, h);
            glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
            glClear(GL_COLOR_BUFFER_BIT);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            if (status_.loading)
                ++loadingFrames_;
            if (done) {
                if (!o_.windowScreenshot.empty())
                    writeImage(o_.windowScreenshot, window_.readBack());
                finishScript();
                return 0;
            }
            glfwSwapBuffers(window_.handle());
            if (scripted_ && !ready())
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        if (scripted_)
            throw Error("keylight view: the window was closed before the script finished");
        return 0;
    }

private:
    enum class Drag { None, Orbit, Light, Gizmo, TfPoint };

    // ---- state changes shared by the person and the script -------------------------------

    TransferFunction loadTf(const std::string& spec, const std::string& volume) {
        return loadTransferFunction(spec.empty() ? o_.defaultTransferFunction(volume) : spec);
    }

    void startLoad(const std::string& volume, TransferFunction tf) {
        currentTf_ = tf;
        auto loader = o_.loadVolume;
        auto placement = placement_; // the loaded volume's orientation, for saved views
        {
            const std::lock_guard<std::mutex> lock(placement->mutex);
            placement->orientation.reset();
        }
        worker_.load(
            [loader, volume, placement] {
                Volume v = loader(volume);
                const std::lock_guard<std::mutex> lock(placement->mutex);
                placement->orientation = orientationOf(v);
                return v;
            },
            std::move(tf),
            volume.empty() ? "built-in scene" : fs::path(volume).filename().string());
        requestedKey_.clear();
        lastFullKey_.clear();
    }

    /// Makes v the current view, reloading the volume or transfer function if they changed.
    void applyView(ViewState v) {
        if (v.transferFunction.empty())
            v.transferFunction = o_.defaultTransferFunction(v.volume);
        const bool newVolume = v.volume != state_.volume;
        if (newVolume || v.transferFunction != state_.transferFunction) {
            TransferFunction tf = loadTf(v.transferFunction, v.volume);
            if (newVolume) {
                startLoad(v.volume, std::move(tf));
            } else {
                currentTf_ = tf;
                if (editor_.active())
                    editor_.reset(tf, editor_.volumeWindow());
                tfEdited_ = false;
                worker_.setTransferFunction(std::move(tf));
            }
            requestedKey_.clear();
            lastFullKey_.clear();
        }
        state_ = std::move(v);
    }

    void press(glm::dvec2 pos, bool shift, bool gizmo) {
        drag_ = gizmo ? Drag::Gizmo : shift ? Drag::Light : Drag::Orbit;
        dragLast_ = pos;
        moved_ = false;
    }

    void move(glm::dvec2 pos) {
        const glm::dvec2 d = pos - dragLast_;
        if (drag_ == Drag::None || drag_ == Drag::TfPoint || (d.x == 0 && d.y == 0))
            return;
        RenderParams& p = state_.params;
        const glm::ivec2 size(p.width, p.height);
        if (drag_ == Drag::Orbit)
            orbit(p.camera, d, size);
        else if (drag_ == Drag::Light)
            p.keyLight.direction = rotateLightOnImage(p.camera, p.keyLight.direction, d, size);
        else
            p.keyLight.direction =
                rotateLightOnGizmo(p.camera, p.keyLight.direction, dragLast_, pos);
        dragLast_ = pos;
        moved_ = true;
        lastMove_ = seconds();
    }

    void release() { drag_ = Drag::None; }

    std::string unexportedNote() const {
        return tfEdited_ ? " (the transfer-function edits are not in it: export them first)" : "";
    }

    /// The view to save: the state and the loaded volume's orientation (when it has loaded).
    ViewState savedState() const {
        ViewState s = state_;
        const std::lock_guard<std::mutex> lock(placement_->mutex);
        s.orientation = placement_->orientation;
        return s;
    }

    /// "; warning: ..." when a view was saved with the current volume placed otherwise.
    std::string placementWarning(const ViewState& v) const {
        if (v.volume != state_.volume)
            return "";
        const std::lock_guard<std::mutex> lock(placement_->mutex);
        if (!placement_->orientation)
            return "";
        const std::string why = orientationMismatch(v, *placement_->orientation);
        return why.empty() ? "" : "; warning: " + why;
    }

    void key(const std::string& k, bool ctrl) {
        if (ctrl && k == "S") {
            saveView(viewFile_, savedState());
            message("saved the view to " + viewFile_ + unexportedNote());
        } else if (ctrl && k == "O") {
            ViewState v = loadView(viewFile_);
            const std::string warning = placementWarning(v);
            applyView(std::move(v));
            message("loaded the view from " + viewFile_ + warning);
        } else if (k == "S") {
            screenshot(nextShotName(), false);
        } else if (k == "R") {
            state_.params.camera = home_.camera;
            state_.params.keyLight = home_.keyLight;
        } else if (k == "1" || k == "2" || k == "3") {
            std::string why;
            if (auto m = toggleCue(state_.params.mode, k[0] - '0', &why))
                state_.params.mode = *m;
            else
                message(std::string("cue ") + "GLO"[k[0] - '1'] + ": " + why);
        }
    }

    /// A "set" event: patches the view's JSON, so values are checked exactly as in a view file.
    void set(const std::string& param, const json& value, const std::string& source) {
        json j = viewToJson(state_);
        if (param == "light_scale")
            j["light_volume"]["scale"] = value;
        else if (param == "softness" || param == "chroma" || param == "axis_blend")
            j["light_volume"][param] = value;
        else if (param == "ka" || param == "kd" || param == "ks" || param == "shininess")
            j["fill_light"][param] = value;
        else
            j[param] = value;
        applyView(viewFromJson(j, source));
    }

    // ---- the transfer-function editor (person and script alike) -------------------------

    TfEditor& editor() {
        if (!editor_.active())
            throw InputError("the transfer-function editor starts once the volume is loaded");
        return editor_;
    }

    /// Only the transfer function changed: the renderer rebuilds what depends on it (the light
    /// volume and the occupancy grid), not the shape volume.
    void tfChanged() {
        worker_.setTransferFunction(editor_.function());
        tfEdited_ = true;
        requestedKey_.clear();
        lastFullKey_.clear();
    }

    void tfAdd(glm::dvec2 at) {
        editor().addPoint(at.x, at.y);
        tfChanged();
    }

    void tfPress(std::size_t i) {
        const auto& points = editor().function().opacity;
        if (i >= points.size())
            throw InputError("no opacity point " + std::to_string(i) +
                             "; the transfer function "
                             "has " +
                             std::to_string(points.size()));
        drag_ = Drag::TfPoint;
        tfDragIndex_ = i;
        tfDragStart_ = {editor_.toAxis(points[i].x), points[i].alpha};
        moved_ = false;
    }

    /// Moves the dragged point a fraction of the way from where the drag started to `to`.
    void tfMove(glm::dvec2 to, double fraction) {
        if (drag_ != Drag::TfPoint)
            return;
        const glm::dvec2 at = tfDragStart_ + (to - tfDragStart_) * fraction;
        editor_.movePoint(tfDragIndex_, at.x, at.y);
        tfChanged();
        moved_ = true;
        lastMove_ = seconds();
    }

    void tfDelete(std::size_t i) {
        editor().deletePoint(i);
        tfChanged();
    }

    void tfPreset(const std::string& name) {
        editor().setColorMap(loadTransferFunction(name));
        tfChanged();
    }

    void tfWindow(double lo, double hi) {
        editor().setWindow(lo, hi);
        tfChanged();
    }

    /// Writes the edited function; the view then names the file, so a saved view renders it.
    void tfExport(const std::string& path) {
        editor().exportTo(path, o_.force);
        state_.transferFunction = path;
        tfFile_ = path;
        currentTf_ = editor_.function();
        tfEdited_ = false;
        message("exported the transfer function to " + path);
    }

    void screenshot(const std::string& path, bool mayReplace) {
        if (!mayReplace && fs::exists(path))
            throw InputError(path + ": exists; not replaced (use --force)");
        pendingShots_.push_back(path);
        writePendingShots();
    }

    std::string nextShotName() const {
        char name[64];
        for (int i = 1;; ++i) {
            std::snprintf(name, sizeof name, "keylight-shot-%03d.png", i);
            if (!fs::exists(name))
                return name;
        }
    }

    void writePendingShots() {
        if (pendingShots_.empty() || lastFullKey_ != paramsKey(state_.params))
            return;
        for (const auto& path : pendingShots_) {
            writeImage(path, lastFull_.image);
            message("wrote " + path);
        }
        pendingShots_.clear();
    }

    void message(const std::string& text) {
        message_ = text;
        if (scripted_)
            std::fprintf(stderr, "keylight view: %s\n", text.c_str());
    }

    // ---- frames --------------------------------------------------------------------------

    bool interacting() const {
        const bool dragging = drag_ != Drag::None && moved_ &&
                              (scripted_ || seconds() - lastMove_ < kRefineAfterStillSeconds);
        return dragging || widgetActive_;
    }

    void updateRequest() {
        const bool preview = interacting();
        const bool lightMoving = drag_ == Drag::Light || drag_ == Drag::Gizmo;
        const RenderParams p = preview ? previewParams(state_.params, lightMoving) : state_.params;
        const std::string k = paramsKey(p);
        if (k == requestedKey_)
            return;
        requestedKey_ = k;
        lastRequest_ = worker_.render(p, preview);
    }

    void takeFrame() {
        std::optional<Frame> f = worker_.takeFrame();
        if (!f)
            return;
        window_.upload(f->image);
        (f->preview ? previewFrames_ : fullFrames_)++;
        if (!f->preview) {
            lastFullKey_ = paramsKey(f->params);
            lastFull_ = *f;
        }
        shown_ = std::move(*f);
        if (scripted_)
            writePendingShots();
        else
            guarded([&] { writePendingShots(); });
    }

    /// The worker has rendered everything asked for and the newest frame is on screen.
    bool ready() const { return status_.idle && status_.lastDone >= lastRequest_; }

    /// Runs the next scripted action once the previous one's frame is shown; true when done.
    bool stepScript() {
        // Mid-drag the preview of the last move must be shown; otherwise the full frame.
        const bool settled = status_.ready && ready() && lastRequest_ > 0 &&
                             (drag_ != Drag::None || lastFullKey_ == paramsKey(state_.params));
        if (!settled)
            return false;
        if (!scriptStarted_) {
            scriptStarted_ = true;
            startTotals_ = worker_.kernelTotals();
            startFrames_ = {previewFrames_, fullFrames_};
        }
        if (next_ < script_.size()) {
            const Action& a = script_[next_++];
            try {
                runAction(a);
            } catch (const InputError& e) {
                const std::string what = e.what();
                throw what.rfind(a.origin, 0) == 0 ? e : InputError(a.origin + ": " + what);
            }
            return false;
        }
        return pendingShots_.empty();
    }

    void runAction(const Action& a) {
        switch (a.kind) {
        case Action::Kind::Press:
            press(a.pos, a.shift, a.gizmo);
            break;
        case Action::Kind::Move:
            move(a.pos);
            break;
        case Action::Kind::Release:
            release();
            break;
        case Action::Kind::Wheel:
            zoom(state_.params.camera, a.notches);
            break;
        case Action::Kind::Key:
            key(a.key, a.ctrl);
            break;
        case Action::Kind::Set:
            set(a.param, a.value, a.origin);
            break;
        case Action::Kind::SaveView:
            saveView(a.path, savedState());
            message("saved the view to " + a.path + unexportedNote());
            break;
        case Action::Kind::LoadView:
            applyView(loadView(a.path));
            break;
        case Action::Kind::Screenshot:
            screenshot(a.path, o_.force);
            break;
        case Action::Kind::TfAdd:
            tfAdd(a.pos);
            break;
        case Action::Kind::TfPress:
            tfPress(a.index);
            break;
        case Action::Kind::TfMove:
            tfMove(a.pos, a.fraction);
            break;
        case Action::Kind::TfRelease:
            release();
            break;
        case Action::Kind::TfDelete:
            tfDelete(a.index);
            break;
        case Action::Kind::TfPreset:
            tfPreset(a.name);
            break;
        case Action::Kind::TfWindow:
            tfWindow(a.pos.x, a.pos.y);
            break;
        case Action::Kind::TfExport:
            tfExport(a.path);
            break;
        }
    }

    void finishScript() {
        if (!o_.screenshot.empty()) {
            writeImage(o_.screenshot, lastFull_.image);
            std::fprintf(stderr, "keylight view: wrote %s (%dx%d, %s)\n", o_.screenshot.c_str(),
                         lastFull_.image.width, lastFull_.image.height,
                         modeName(lastFull_.params.mode));
        }
        const auto totals = worker_.kernelTotals();
        json stats = {{"frames", {{"preview", previewFrames_}, {"full", fullFrames_}}},
                      {"script_frames",
                       {{"preview", previewFrames_ - startFrames_.first},
                        {"full", fullFrames_ - startFrames_.second}}},
                      {"kernels", kernelsJson(totals)},
                      {"script_kernels", kernelsJson(minus(totals, startTotals_))},
                      {"events", script_.size()},
                      {"ui_frames_while_loading", loadingFrames_}};
        std::printf("keylight-view-stats %s\n", stats.dump().c_str());
        std::fflush(stdout);
        if (!o_.stats.empty()) {
            std::ofstream out(o_.stats);
            out << stats.dump(2) << "\n";
            if (!out)
                throw InputError(o_.stats + ": cannot write the statistics");
        }
    }

    // ---- drawing and the person's input ----------------------------------------------------

    /// Where the image goes: left of the panel, as large as fits, aspect kept.
    void imageRect(ImVec2& lo, ImVec2& hi) const {
        const ImVec2 win = ImGui::GetIO().DisplaySize;
        const float aw = std::max(1.0f, win.x - kPanelWidth), ah = std::max(1.0f, win.y);
        const float s = std::min(aw / float(state_.params.width), ah / float(state_.params.height));
        const float w = s * float(state_.params.width), h = s * float(state_.params.height);
        lo = ImVec2((aw - w) * 0.5f, (ah - h) * 0.5f);
        hi = ImVec2(lo.x + w, lo.y + h);
    }

    glm::dvec2 toImage(ImVec2 screen) const {
        ImVec2 lo, hi;
        imageRect(lo, hi);
        const double s = double(state_.params.width) / std::max(1.0f, hi.x - lo.x);
        return {(screen.x - lo.x) * s, (screen.y - lo.y) * s};
    }

    void drawImage() {
        ImVec2 lo, hi;
        imageRect(lo, hi);
        ImDrawList* dl = ImGui::GetBackgroundDrawList();
        if (shown_.image.width > 0)
            dl->AddImage(window_.texture(), lo, hi);
        std::string note;
        if (status_.loading) {
            static const char spin[] = "|/-\\";
            char text[512];
            std::snprintf(text, sizeof text, "%c loading %s ... %.1f s",
                          spin[int(status_.loadingSeconds * 8) % 4], status_.what.c_str(),
                          status_.loadingSeconds);
            note = text;
        } else if (!status_.ready && !status_.error.empty()) {
            note = status_.error;
        } else if (shown_.image.width == 0) {
            note = "rendering the first frame ...";
        } else if (!status_.idle || shown_.preview) {
            note = shown_.preview ? "preview (1/2 size, 2x step)" : "refining ...";
        }
        if (!note.empty()) {
            const ImVec2 at(lo.x + 8, lo.y + 8);
            const ImVec2 sz = ImGui::CalcTextSize(note.c_str());
            dl->AddRectFilled(ImVec2(at.x - 4, at.y - 2), ImVec2(at.x + sz.x + 4, at.y + sz.y + 2),
                              IM_COL32(0, 0, 0, 160));
            dl->AddText(at, IM_COL32(255, 255, 255, 255), note.c_str());
            if (status_.loading && !status_.loadingStage.empty()) {
                // The loader's stage and how much of it is done (common/progress.h).
                const float w = std::max(sz.x, 240.0f), y = at.y + sz.y + 8;
                const std::string stage = status_.loadingStage + " " +
                                          std::to_string(int(status_.loadingFraction * 100)) + "%";
                dl->AddRectFilled(ImVec2(at.x - 4, y - 2), ImVec2(at.x + w + 4, y + 34),
                                  IM_COL32(0, 0, 0, 160));
                dl->AddText(ImVec2(at.x, y), IM_COL32(255, 255, 255, 255), stage.c_str());
                dl->AddRect(ImVec2(at.x, y + 18), ImVec2(at.x + w, y + 30),
                            IM_COL32(200, 200, 200, 255));
                dl->AddRectFilled(ImVec2(at.x, y + 18),
                                  ImVec2(at.x + w * float(status_.loadingFraction), y + 30),
                                  IM_COL32(120, 180, 255, 255));
            }
        }
    }

    void handleMouse() {
        const ImGuiIO& io = ImGui::GetIO();
        ImVec2 lo, hi;
        imageRect(lo, hi);
        const ImVec2 m = io.MousePos;
        const bool overImage =
            !io.WantCaptureMouse && m.x >= lo.x && m.x < hi.x && m.y >= lo.y && m.y < hi.y;
        if (drag_ != Drag::Gizmo && drag_ != Drag::TfPoint) {
            if (overImage && ImGui::IsMouseClicked(ImGuiMouseButton_Left))
                press(toImage(m), io.KeyShift, false);
            if (drag_ != Drag::None && ImGui::IsMouseDown(ImGuiMouseButton_Left))
                move(toImage(m));
            if (drag_ != Drag::None && !ImGui::IsMouseDown(ImGuiMouseButton_Left))
                release();
        }
        if (overImage && io.MouseWheel != 0.0f)
            zoom(state_.params.camera, io.MouseWheel);
    }

    void handleKeys() {
        const ImGuiIO& io = ImGui::GetIO();
        if (io.WantCaptureKeyboard)
            return;
        const std::pair<int, const char*> keys[] = {{GLFW_KEY_S, "S"}, {GLFW_KEY_R, "R"},
                                                    {GLFW_KEY_O, "O"}, {GLFW_KEY_1, "1"},
                                                    {GLFW_KEY_2, "2"}, {GLFW_KEY_3, "3"}};
        for (const auto& [code, name] : keys)
            if (ImGui::IsKeyPressed(code, false)) {
                if (std::string(name) == "O" && !io.KeyCtrl)
                    continue;
                guarded([&] { key(name, io.KeyCtrl); });
            }
    }

    /// Interactive actions report a user's mistake in the panel instead of ending the viewer.
    template <class F> void guarded(F&& f) {
        try {
            f();
        } catch (const Error& e) {
            message(e.what());
        }
    }

    bool sliderD(const char* label, double& v, double lo, double hi, const char* fmt = "%.3f",
                 bool log = false) {
        return ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, fmt,
                                   log ? ImGuiSliderFlags_Logarithmic : 0);
    }

    void drawGizmo() {
        RenderParams& p = state_.params;
        const float size = 120.0f;
        const ImVec2 at = ImGui::GetCursorScreenPos();
        ImGui::InvisibleButton("light gizmo", ImVec2(size, size));
        const ImVec2 c(at.x + size * 0.5f, at.y + size * 0.5f);
        const float r = size * 0.5f - 6.0f;
        auto toGizmo = [&](ImVec2 m) { return glm::dvec2((m.x - c.x) / r, -(m.y - c.y) / r); };
        if (ImGui::IsItemActivated())
            press(toGizmo(ImGui::GetIO().MousePos), false, true);
        if (ImGui::IsItemActive() && drag_ == Drag::Gizmo)
            move(toGizmo(ImGui::GetIO().MousePos));
        if (ImGui::IsItemDeactivated() && drag_ == Drag::Gizmo)
            release();
        ImDrawList* dl = ImGui::GetWindowDrawList();
        dl->AddCircleFilled(c, r, IM_COL32(50, 55, 65, 255), 48);
        dl->AddCircle(c, r, IM_COL32(160, 160, 170, 255), 48, 1.5f);
        dl->AddLine(ImVec2(c.x - r, c.y), ImVec2(c.x + r, c.y), IM_COL32(90, 90, 100, 255));
        dl->AddLine(ImVec2(c.x, c.y - r), ImVec2(c.x, c.y + r), IM_COL32(90, 90, 100, 255));
        const GizmoPoint g = lightOnGizmo(p.camera, p.keyLight.direction);
        const ImVec2 dot(c.x + float(g.xy.x) * r, c.y - float(g.xy.y) * r);
        dl->AddLine(c, dot, IM_COL32(255, 220, 120, 200), 1.5f);
        if (g.front)
            dl->AddCircleFilled(dot, 7.0f, IM_COL32(255, 220, 120, 255));
        else
            dl->AddCircle(dot, 7.0f, IM_COL32(255, 220, 120, 255), 16, 2.0f);
        ImGui::SameLine();
        ImGui::TextWrapped("Key light: drag the ball (or Shift+drag the image). Filled: in "
                           "front, ring: behind the volume.");
    }

    /// Histogram (log count) under the opacity curve, the colour bar, and the editor's controls.
    void drawTfEditor() {
        if (!editor_.active() ||
            !ImGui::CollapsingHeader("transfer-function editor", ImGuiTreeNodeFlags_DefaultOpen))
            return;
        const TransferFunction& tf = editor_.function();
        const float width = ImGui::GetContentRegionAvail().x, height = 110.0f, bar = 12.0f;
        const ImVec2 at = ImGui::GetCursorScreenPos();
        ImGui::InvisibleButton("tf canvas", ImVec2(width, height),
                               ImGuiButtonFlags_MouseButtonLeft |
                                   ImGuiButtonFlags_MouseButtonRight);
        const auto toCanvas = [&](ImVec2 m) {
            return glm::dvec2(std::clamp((m.x - at.x) / width, 0.0f, 1.0f),
                              std::clamp(1.0f - (m.y - at.y) / height, 0.0f, 1.0f));
        };
        const glm::dvec2 mouse = toCanvas(ImGui::GetIO().MousePos);
        const double du = 7.0 / width, da = 7.0 / height; // a handle's radius, in axis units
        if (ImGui::IsItemActivated() && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
            const int near = editor_.pointNear(mouse.x, mouse.y, du, da);
            guarded([&] {
                if (near >= 0) {
                    tfPress(std::size_t(near));
                } else {
                    const std::size_t added = editor_.addPoint(mouse.x, mouse.y);
                    tfChanged();
                    tfPress(added);
                }
            });
        }
        if (ImGui::IsItemActive() && drag_ == Drag::TfPoint &&
            ImGui::IsMouseDown(ImGuiMouseButton_Left))
            guarded([&] { tfMove(mouse, 1.0); });
        if (ImGui::IsItemDeactivated() && drag_ == Drag::TfPoint)
            release();
        if (ImGui::IsItemClicked(ImGuiMouseButton_Right)) {
            const int near = editor_.pointNear(mouse.x, mouse.y, du, da);
            if (near >= 0)
                guarded([&] { tfDelete(std::size_t(near)); });
        }
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("click: add a point, drag: move it, right-click: delete it\n"
                              "value %.4g, opacity %.3f",
                              editor_.toData(mouse.x), mouse.y);

        ImDrawList* dl = ImGui::GetWindowDrawList();
        dl->AddRectFilled(at, ImVec2(at.x + width, at.y + height), IM_COL32(30, 32, 38, 255));
        // Histogram: log(1 + count) of the voxels whose value falls under each column.
        if (status_.histogram && !status_.histogram->empty()) {
            const auto& h = *status_.histogram;
            const double top = std::log1p(*std::max_element(h.begin(), h.end()));
            const glm::dvec2 vw = editor_.volumeWindow();
            for (int px = 0; px < int(width); ++px) {
                const double f = (editor_.toData((px + 0.5) / width) - vw.x) / (vw.y - vw.x);
                if (f < 0.0 || f > 1.0 || top <= 0.0)
                    continue;
                const double c = h[std::min(h.size() - 1, std::size_t(f * double(h.size())))];
                const float y = float(std::log1p(c) / top) * height;
                dl->AddLine(ImVec2(at.x + px + 0.5f, at.y + height),
                            ImVec2(at.x + px + 0.5f, at.y + height - y),
                            IM_COL32(90, 95, 110, 255));
            }
        }
        // Opacity curve, then the point handles.
        std::vector<ImVec2> curve;
        for (int px = 0; px <= int(width); px += 2) {
            const double a = tf.alpha(editor_.toData(px / width));
            curve.emplace_back(at.x + px, at.y + float(1.0 - a) * height);
        }
        dl->AddPolyline(curve.data(), int(curve.size()), IM_COL32(255, 255, 255, 230), 0, 1.5f);
        for (std::size_t i = 0; i < tf.opacity.size(); ++i) {
            const double u = editor_.toAxis(tf.opacity[i].x);
            if (u < -0.001 || u > 1.001)
                continue;
            const ImVec2 c(at.x + float(u) * width,
                           at.y + float(1.0 - tf.opacity[i].alpha) * height);
            const bool dragged = drag_ == Drag::TfPoint && i == tfDragIndex_;
            dl->AddCircleFilled(
                c, 5.0f, dragged ? IM_COL32(255, 220, 120, 255) : IM_COL32(240, 240, 240, 255));
        }
        // The colour map under the canvas.
        const ImVec2 barAt = ImGui::GetCursorScreenPos();
        for (int px = 0; px < int(width); ++px) {
            const glm::dvec3 c = tf.color(editor_.toData((px + 0.5) / width));
            dl->AddLine(
                ImVec2(barAt.x + px + 0.5f, barAt.y), ImVec2(barAt.x + px + 0.5f, barAt.y + bar),
                IM_COL32(int(c.r * 255 + 0.5), int(c.g * 255 + 0.5), int(c.b * 255 + 0.5), 255));
        }
        ImGui::Dummy(ImVec2(width, bar));

        if (ImGui::BeginCombo("colour map", editor_.colorMapName().c_str())) {
            for (std::size_t i = 0; i < colorMaps_.size(); ++i) {
                if (i == builtinCount_)
                    ImGui::Separator(); // ParaView's maps after the built-ins
                if (ImGui::Selectable(colorMaps_[i].c_str(),
                                      colorMaps_[i] == editor_.colorMapName()))
                    guarded([&] { tfPreset(colorMaps_[i]); });
            }
            ImGui::EndCombo();
        }
        if (!ImGui::IsAnyItemActive()) {
            windowEdit_[0] = editor_.window().x;
            windowEdit_[1] = editor_.window().y;
        }
        ImGui::InputScalarN("window", ImGuiDataType_Double, windowEdit_, 2, nullptr, nullptr,
                            "%.4g", ImGuiInputTextFlags_EnterReturnsTrue);
        if (ImGui::IsItemDeactivatedAfterEdit())
            guarded([&] { tfWindow(windowEdit_[0], windowEdit_[1]); });
        ImGui::SameLine();
        if (ImGui::SmallButton("data"))
            guarded([&] { tfWindow(editor_.volumeWindow().x, editor_.volumeWindow().y); });
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("rescale the transfer function to the volume's data range");
        ImGui::InputText("##tfexport", &tfExportPath_);
        ImGui::SameLine();
        if (ImGui::Button("export TF"))
            guarded([&] { tfExport(tfExportPath_); });
    }

    void drawPanel() {
        const ImVec2 win = ImGui::GetIO().DisplaySize;
        ImGui::SetNextWindowPos(ImVec2(win.x - kPanelWidth, 0));
        ImGui::SetNextWindowSize(ImVec2(kPanelWidth, win.y));
        ImGui::Begin("keylight", nullptr,
                     ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                         ImGuiWindowFlags_NoCollapse);
        RenderParams& p = state_.params;
        ImGui::TextWrapped("%s", status_.what.c_str());
        if (!status_.device.empty())
            ImGui::TextDisabled("%s", status_.device.c_str());
        if (!status_.error.empty())
            ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", status_.error.c_str());
        if (shown_.image.width > 0) {
            ImGui::Text("%s frame %dx%d: %.1f ms", shown_.preview ? "preview" : "full",
                        shown_.image.width, shown_.image.height, shown_.wallMs);
            if (ImGui::BeginTable("kernels", 3)) {
                ImGui::TableSetupColumn("kernel");
                ImGui::TableSetupColumn("enqueues");
                ImGui::TableSetupColumn("ms");
                ImGui::TableHeadersRow();
                for (const auto& [name, s] : shown_.kernels) {
                    ImGui::TableNextRow();
                    ImGui::TableNextColumn();
                    ImGui::TextUnformatted(name.c_str());
                    ImGui::TableNextColumn();
                    ImGui::Text("%llu", (unsigned long long)s.enqueues);
                    ImGui::TableNextColumn();
                    ImGui::Text("%.2f", s.totalMs);
                }
                ImGui::EndTable();
            }
        }
        ImGui::Separator();

        int mode =
            int(std::find(allModes().begin(), allModes().end(), p.mode) - allModes().begin());
        if (ImGui::BeginCombo("mode", modeName(p.mode))) {
            for (int i = 0; i < int(allModes().size()); ++i)
                if (ImGui::Selectable(modeName(allModes()[i]), i == mode))
                    p.mode = allModes()[i];
            ImGui::EndCombo();
        }
        sliderD("c", p.c, -1.0, 1.0);
        sliderD("k_a", p.fill.ka, 0.0, 2.0);
        sliderD("k_d", p.fill.kd, 0.0, 2.0);
        sliderD("k_s", p.fill.ks, 0.0, 2.0);
        sliderD("shininess", p.fill.shininess, 1.0, 256.0, "%.1f", true);
        sliderD("softness", p.light.softness, 0.0, 1.0);
        sliderD("chroma", p.light.chroma, 0.0, 1.0);
        ImGui::Checkbox("axis blend", &p.light.axisBlend);
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("blend the light sweeps of the axes nearest the key light: no "
                              "popping where the sweep axis switches");
        ImGui::Text("light scale");
        for (const auto& [label, value] :
             {std::pair<const char*, double>{"1", 1.0}, {"1/2", 0.5}, {"1/4", 0.25}}) {
            ImGui::SameLine();
            if (ImGui::RadioButton(label, p.light.scale == value))
                p.light.scale = value;
        }
        sliderD("step", p.stepScale, 0.125, 4.0, "%.3f", true);
        ImGui::Text("integration");
        for (Integration i : allIntegrations()) {
            ImGui::SameLine();
            if (ImGui::RadioButton(integrationName(i), p.integration == i))
                p.integration = i;
        }
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("preintegrated: the transfer function between samples (METHOD M24); "
                              "split: through the data at the segment's midpoint, with the box "
                              "entry and exit segments");
        double bg[3] = {p.background.x, p.background.y, p.background.z};
        float bgf[3] = {float(bg[0]), float(bg[1]), float(bg[2])};
        if (ImGui::ColorEdit3("background", bgf))
            p.background = glm::dvec3(bgf[0], bgf[1], bgf[2]);

        const std::string tfLabel =
            state_.transferFunction.empty() ? "(default)" : state_.transferFunction;
        if (ImGui::BeginCombo("transfer fn", tfLabel.c_str())) {
            for (const auto& name : builtinTransferFunctionNames())
                if (ImGui::Selectable(name.c_str(), name == state_.transferFunction))
                    guarded([&] { setTf(name); });
            ImGui::EndCombo();
        }
        ImGui::InputTextWithHint("##tffile", "ParaView preset .json", &tfFile_);
        ImGui::SameLine();
        if (ImGui::Button("load TF"))
            guarded([&] { setTf(tfFile_); });
        drawTfEditor();

        ImGui::Separator();
        drawGizmo();
        ImGui::Text("camera az %.1f el %.1f dist %.2f", p.camera.azimuthDeg, p.camera.elevationDeg,
                    p.camera.distance);
        const glm::dvec3 w = glm::normalize(p.keyLight.direction);
        ImGui::Text("light %.3f, %.3f, %.3f", w.x, w.y, w.z);

        ImGui::Separator();
        ImGui::InputText("view file", &viewFile_);
        if (ImGui::Button("save (Ctrl+S)"))
            guarded([&] { key("S", true); });
        ImGui::SameLine();
        if (ImGui::Button("load (Ctrl+O)"))
            guarded([&] { key("O", true); });
        ImGui::SameLine();
        if (ImGui::Button("screenshot (S)"))
            guarded([&] { key("S", false); });
        ImGui::TextDisabled("drag: orbit, wheel: zoom, R: reset, 1/2/3: GI/L/O");
        if (!message_.empty())
            ImGui::TextWrapped("%s", message_.c_str());

        widgetActive_ = ImGui::IsAnyItemActive() && drag_ != Drag::Gizmo;
        ImGui::End();
    }

    void setTf(const std::string& spec) {
        ViewState v = state_;
        v.transferFunction = spec;
        applyView(v);
    }

    const ViewerOptions& o_;
    Window& window_;
    RenderWorker worker_;
    ViewState state_;
    RenderParams home_;
    std::string viewFile_, tfFile_, message_;

    std::vector<Action> script_;
    std::size_t next_ = 0;
    bool scripted_ = false, scriptStarted_ = false;
    std::map<std::string, KernelStat> startTotals_;
    std::pair<long, long> startFrames_{0, 0};

    TfEditor editor_;
    TransferFunction currentTf_; ///< what the worker was last given, before any edit
    std::uint64_t editorLoads_ = 0;
    bool tfEdited_ = false;
    std::size_t tfDragIndex_ = 0;
    glm::dvec2 tfDragStart_{0.0};
    std::vector<std::string> colorMaps_; ///< the built-ins, then ParaView's maps
    std::size_t builtinCount_ = 0;
    std::string tfExportPath_ = "keylight-tf.json";
    double windowEdit_[2] = {0.0, 1.0};

    Drag drag_ = Drag::None;
    glm::dvec2 dragLast_{0.0};
    bool moved_ = false, widgetActive_ = false;
    double lastMove_ = 0;

    WorkerStatus status_;
    std::string requestedKey_, lastFullKey_;
    std::uint64_t lastRequest_ = 0;
    Frame shown_, lastFull_;
    long previewFrames_ = 0, fullFrames_ = 0;
    long loadingFrames_ = 0; ///< UI frames drawn while a volume loaded (the UI never froze)
    struct Placement {
        std::mutex mutex; ///< written by the loader on the worker thread
        std::optional<ViewOrientation> orientation;
    };
    std::shared_ptr<Placement> placement_ = std::make_shared<Placement>();
    std::vector<std::string> pendingShots_;
};

} // namespace

int runViewer(const ViewerOptions& options) {
    const int w = options.initial.params.width, h = options.initial.params.height;
    Window window(w + int(kPanelWidth), std::max(h, kMinWindowHeight), "keylight view");
    ViewerApp app(options, window);
    return app.run();
}

} // namespace keylight::viewer
