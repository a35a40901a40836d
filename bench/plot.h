#pragma once
// Small PNG charts drawn with OpenCV (already a dependency), so the bench needs no plotting
// package: scatter and line series on linear or log axes, with a legend.
#include <filesystem>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace keylight::bench {

enum class Marker { Dot, Square, Triangle, Ring, None };

struct PlotSeries {
    std::string name;
    glm::ivec3 rgb{0, 0, 0};
    std::vector<glm::dvec2> points;
    bool line = false; ///< join the points in the order given
    Marker marker = Marker::Dot;
    int size = 4; ///< marker radius in pixels
};

struct PlotSpec {
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;
    std::vector<PlotSeries> series;
    std::vector<std::string> notes; ///< lines under the legend
};

/// Writes the chart as a PNG; throws Error if it cannot be written.
void writePlot(const std::filesystem::path& path, const PlotSpec& spec);

} // namespace keylight::bench
