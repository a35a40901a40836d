#pragma once
// `keylight view`: a GLFW + Dear ImGui window over the OpenCL renderer, with orbit, light and
// parameter controls, a preview level of detail while interacting, and scripted (headless) runs.
#include "common/view_state.h"
#include "common/volume.h"
#include "host/device.h"

#include <functional>
#include <string>

namespace keylight::viewer {

struct ViewerOptions {
    ViewState initial; ///< first view: params (incl. image size), transfer function, volume
    /// Reads a volume file ("" = the built-in scene); runs on the render thread.
    std::function<Volume(const std::string& path)> loadVolume;
    /// The transfer function to use for a volume whose view names none.
    std::function<std::string(const std::string& volumePath)> defaultTransferFunction;
    std::string viewFile = "keylight-view.json"; ///< Ctrl+S / Ctrl+O
    std::string script;                          ///< event script to replay (then exit)
    std::string screenshot;                      ///< final full-quality frame (then exit)
    std::string stats;            ///< kernel counts as JSON (with --script/--screenshot)
    std::string windowScreenshot; ///< the whole window, UI included, at the end of a script
    bool force = false;           ///< scripted screenshots may replace files
    std::string device;
    SamplingPath sampling = SamplingPath::Auto;
};

/// Opens the window and runs until it is closed (or the script is done). Throws Error when there
/// is no display or no OpenGL, before the volume is read.
int runViewer(const ViewerOptions& options);

} // namespace keylight::viewer
