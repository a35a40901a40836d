#include "viewer/tf_editor.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace keylight::viewer {

namespace {

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

} // namespace

std::vector<double> histogram(const Volume& volume, int bins) {
    KEYLIGHT_CHECK(bins >= 1, "a histogram needs at least one bin");
    std::vector<double> counts(std::size_t(bins), 0.0);
    for (float f : volume.f) {
        const int b = std::clamp(int(double(f) * bins), 0, bins - 1);
        counts[std::size_t(b)] += 1.0;
    }
    return counts;
}

void TfEditor::reset(const TransferFunction& tf, glm::dvec2 volumeWindow) {
    tf_ = tf;
    volumeWindow_ = volumeWindow;
    window_ = volumeWindow;
    if (tf_.domain == TfDomain::Normalized) {
        const auto toData = [&](double f) {
            return volumeWindow.x + f * (volumeWindow.y - volumeWindow.x);
        };
        for (auto& c : tf_.colors)
            c.x = toData(c.x);
        for (auto& o : tf_.opacity)
            o.x = toData(o.x);
        tf_.domain = TfDomain::DataValue;
    }
    colorMap_ = tf.name;
    active_ = true;
}

void TfEditor::checkIndex(std::size_t i, const char* what) const {
    if (i >= tf_.opacity.size())
        throw InputError(std::string(what) + ": no opacity point " + std::to_string(i) +
                         "; the transfer function has " + std::to_string(tf_.opacity.size()) +
                         " (indices 0.." + std::to_string(tf_.opacity.size() - 1) + ")");
}

std::size_t TfEditor::addPoint(double u, double alpha) {
    const double x = toData(std::clamp(u, 0.0, 1.0));
    const auto at = std::upper_bound(tf_.opacity.begin(), tf_.opacity.end(), x,
                                     [](double v, const OpacityPoint& p) { return v < p.x; });
    const auto it = tf_.opacity.insert(at, OpacityPoint{x, std::clamp(alpha, 0.0, 1.0)});
    return std::size_t(it - tf_.opacity.begin());
}

void TfEditor::movePoint(std::size_t i, double u, double alpha) {
    checkIndex(i, "moving a point");
    double x = toData(std::clamp(u, 0.0, 1.0));
    if (i > 0)
        x = std::max(x, tf_.opacity[i - 1].x);
    if (i + 1 < tf_.opacity.size())
        x = std::min(x, tf_.opacity[i + 1].x);
    tf_.opacity[i].x = x;
    tf_.opacity[i].alpha = std::clamp(alpha, 0.0, 1.0);
}

void TfEditor::deletePoint(std::size_t i) {
    checkIndex(i, "deleting a point");
    if (tf_.opacity.size() <= 2)
        throw InputError("deleting a point: the opacity curve keeps at least two points");
    tf_.opacity.erase(tf_.opacity.begin() + std::ptrdiff_t(i));
}

int TfEditor::pointNear(double u, double alpha, double du, double dalpha) const {
    int best = -1;
    double bestD = 1.0;
    for (std::size_t i = 0; i < tf_.opacity.size(); ++i) {
        const double eu = (toAxis(tf_.opacity[i].x) - u) / du;
        const double ea = (tf_.opacity[i].alpha - alpha) / dalpha;
        const double d = eu * eu + ea * ea;
        if (d <= bestD) {
            bestD = d;
            best = int(i);
        }
    }
    return best;
}

void TfEditor::setColorMap(const TransferFunction& preset) {
    if (preset.colors.empty())
        throw InputError("colour map '" + preset.name + "' has no colours");
    const double x0 = preset.colors.front().x, x1 = preset.colors.back().x;
    const double span = x1 > x0 ? x1 - x0 : 1.0;
    tf_.colors.clear();
    for (const auto& c : preset.colors)
        tf_.colors.push_back({toData((c.x - x0) / span), c.rgb});
    tf_.colorSpace = preset.colorSpace;
    tf_.hsvWrap = preset.hsvWrap;
    tf_.nanColor = preset.nanColor;
    colorMap_ = preset.name;
}

void TfEditor::setWindow(double lo, double hi) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
        throw InputError("transfer-function window [" + num(lo) + ", " + num(hi) +
                         "] is invalid; expected finite lo < hi");
    const glm::dvec2 old = window_;
    const auto rescale = [&](double x) { return lo + (x - old.x) / (old.y - old.x) * (hi - lo); };
    for (auto& c : tf_.colors)
        c.x = rescale(c.x);
    for (auto& o : tf_.opacity)
        o.x = rescale(o.x);
    window_ = {lo, hi};
}

void TfEditor::exportTo(const std::filesystem::path& path, bool replace) const {
    std::error_code ec;
    if (replace && std::filesystem::exists(path, ec))
        std::filesystem::remove(path, ec);
    TransferFunction out = tf_;
    out.name = colorMap_.empty() ? "keylight edit" : colorMap_ + " (keylight edit)";
    writeParaViewTransferFunction(path, out);
}

} // namespace keylight::viewer
