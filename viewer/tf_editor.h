#pragma once
// The viewer's transfer-function editor without any window code: opacity points added, dragged
// and deleted on an axis that spans a data window, a colour map chosen from the presets, the
// window rescaled, and the result exported as a ParaView preset that `--tf` reads back.
#include "common/transfer_function.h"
#include "common/volume.h"

#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace keylight::viewer {

/// Voxel counts of the normalized scalar f in equal bins over [0, 1].
std::vector<double> histogram(const Volume& volume, int bins);

class TfEditor {
public:
    /// Starts editing tf for a volume whose raw values [lo, hi] map to f in [0, 1]: points of a
    /// normalized tf are moved to data values, and the axis spans the volume's window.
    void reset(const TransferFunction& tf, glm::dvec2 volumeWindow);
    bool active() const { return active_; }

    /// The function being edited, in data values (domain DataValue).
    const TransferFunction& function() const { return tf_; }
    /// The data range the editor's axis spans, u = 0 at lo and 1 at hi.
    glm::dvec2 window() const { return window_; }
    glm::dvec2 volumeWindow() const { return volumeWindow_; }
    double toData(double u) const { return window_.x + u * (window_.y - window_.x); }
    double toAxis(double x) const { return (x - window_.x) / (window_.y - window_.x); }

    /// Adds an opacity point at axis position u (clamped to [0, 1]) and opacity alpha; returns
    /// its index in the sorted points.
    std::size_t addPoint(double u, double alpha);
    /// Moves point i to (u, alpha), kept between its neighbours so the order never changes.
    void movePoint(std::size_t i, double u, double alpha);
    /// Deletes point i; InputError where that would leave fewer than two points.
    void deletePoint(std::size_t i);
    /// The point nearest (u, alpha) within the given axis distances, or -1.
    int pointNear(double u, double alpha, double du, double dalpha) const;

    /// Takes the colours (points, colour space, HSV wrap, NaN colour) of a preset, stretched over
    /// the window as ParaView stretches a preset over the data range; opacity is kept.
    void setColorMap(const TransferFunction& preset);
    const std::string& colorMapName() const { return colorMap_; }
    /// Rescales every point from the current window to [lo, hi] (ParaView's "rescale to custom
    /// range"); InputError unless lo < hi, both finite.
    void setWindow(double lo, double hi);

    /// Writes the function as a ParaView preset (see writeParaViewTransferFunction); replace
    /// lets an existing file go first.
    void exportTo(const std::filesystem::path& path, bool replace) const;

private:
    void checkIndex(std::size_t i, const char* what) const;

    TransferFunction tf_;
    glm::dvec2 window_{0.0, 1.0}, volumeWindow_{0.0, 1.0};
    std::string colorMap_;
    bool active_ = false;
};

} // namespace keylight::viewer
