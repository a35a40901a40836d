#include "bench/plot.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace keylight::bench {

namespace {

struct Axis {
    bool log;
    double lo, hi; // in plotted units (log10 when log)
    int p0, p1;    // pixel range
    double map(double v) const {
        const double u = log ? std::log10(v) : v;
        return p0 + (u - lo) / (hi - lo) * (p1 - p0);
    }
};

std::string tickText(double v) {
    char buf[32];
    if (std::abs(v) >= 1e4 || (std::abs(v) < 1e-2 && v != 0))
        std::snprintf(buf, sizeof buf, "%.0e", v);
    else
        std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Tick values in data units inside [lo, hi] (plotted units).
std::vector<double> ticks(const Axis& a) {
    std::vector<double> out;
    if (a.log) {
        for (int e = int(std::floor(a.lo)); e <= int(std::ceil(a.hi)); ++e)
            for (double m : {1.0, 2.0, 5.0}) {
                const double v = m * std::pow(10.0, e);
                if (std::log10(v) >= a.lo - 1e-9 && std::log10(v) <= a.hi + 1e-9)
                    out.push_back(v);
            }
        return out;
    }
    const double span = a.hi - a.lo;
    const double raw = span / 6.0;
    const double p = std::pow(10.0, std::floor(std::log10(raw)));
    double step = p;
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (m * p >= raw) {
            step = m * p;
            break;
        }
    for (double v = std::ceil(a.lo / step) * step; v <= a.hi + 1e-9 * span; v += step)
        out.push_back(std::abs(v) < 1e-12 * span ? 0.0 : v);
    return out;
}

void drawMarker(cv::Mat& img, cv::Point p, Marker m, int r, cv::Scalar color) {
    switch (m) {
    case Marker::Dot:
        cv::circle(img, p, r, color, cv::FILLED, cv::LINE_AA);
        break;
    case Marker::Ring:
        cv::circle(img, p, r, color, 2, cv::LINE_AA);
        break;
    case Marker::Square:
        cv::rectangle(img, p - cv::Point(r, r), p + cv::Point(r, r), color, 2, cv::LINE_AA);
        break;
    case Marker::Triangle: {
        std::vector<cv::Point> tri = {p + cv::Point(0, -r - 2), p + cv::Point(r + 2, r),
                                      p + cv::Point(-r - 2, r)};
        cv::polylines(img, tri, true, color, 2, cv::LINE_AA);
        break;
    }
    case Marker::None:
        break;
    }
}

} // namespace

void writePlot(const std::filesystem::path& path, const PlotSpec& spec) {
    const auto font = cv::FONT_HERSHEY_SIMPLEX;
    // The legend column is as wide as its longest entry, so no name or note is cut off.
    int right = 260;
    for (const auto& s : spec.series)
        right = std::max(right, 44 + cv::getTextSize(s.name, font, 0.42, 1, nullptr).width);
    for (const auto& note : spec.notes)
        right = std::max(right, 20 + cv::getTextSize(note, font, 0.38, 1, nullptr).width);
    const int plotWidth = 660, height = 640, left = 80, top = 64, bottom = 70;
    const int width = left + plotWidth + right;
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar black(0, 0, 0), grey(220, 220, 220);

    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    for (const auto& s : spec.series)
        for (const auto& p : s.points) {
            if ((spec.logX && !(p.x > 0)) || (spec.logY && !(p.y > 0)) || !std::isfinite(p.x) ||
                !std::isfinite(p.y))
                continue;
            const double x = spec.logX ? std::log10(p.x) : p.x;
            const double y = spec.logY ? std::log10(p.y) : p.y;
            xlo = std::min(xlo, x), xhi = std::max(xhi, x);
            ylo = std::min(ylo, y), yhi = std::max(yhi, y);
        }
    if (!(xhi >= xlo))
        xlo = 0, xhi = 1;
    if (!(yhi >= ylo))
        ylo = 0, yhi = 1;
    const double xpad = std::max((xhi - xlo) * 0.06, 0.05),
                 ypad = std::max((yhi - ylo) * 0.06, 0.05);
    const Axis ax{spec.logX, xlo - xpad, xhi + xpad, left, width - right};
    const Axis ay{spec.logY, ylo - ypad, yhi + ypad, height - bottom, top};

    for (double t : ticks(ax)) {
        const int x = int(std::lround(ax.map(t)));
        cv::line(img, {x, top}, {x, height - bottom}, grey, 1);
        const std::string s = tickText(t);
        const int w = cv::getTextSize(s, font, 0.45, 1, nullptr).width;
        cv::putText(img, s, {x - w / 2, height - bottom + 20}, font, 0.45, black, 1, cv::LINE_AA);
    }
    for (double t : ticks(ay)) {
        const int y = int(std::lround(ay.map(t)));
        cv::line(img, {left, y}, {width - right, y}, grey, 1);
        const std::string s = tickText(t);
        const int w = cv::getTextSize(s, font, 0.45, 1, nullptr).width;
        cv::putText(img, s, {left - w - 6, y + 5}, font, 0.45, black, 1, cv::LINE_AA);
    }
    cv::rectangle(img, {left, top}, {width - right, height - bottom}, black, 1);
    cv::putText(img, spec.title, {left, 26}, font, 0.6, black, 1, cv::LINE_AA);
    const int xw = cv::getTextSize(spec.xLabel, font, 0.5, 1, nullptr).width;
    cv::putText(img, spec.xLabel, {(left + width - right - xw) / 2, height - 22}, font, 0.5, black,
                1, cv::LINE_AA);
    cv::putText(img, spec.yLabel, {8, top - 14}, font, 0.5, black, 1, cv::LINE_AA);

    int legendY = top + 12;
    for (const auto& s : spec.series) {
        const cv::Scalar color(s.rgb.z, s.rgb.y, s.rgb.x); // OpenCV is BGR
        std::vector<cv::Point> pts;
        for (const auto& p : s.points) {
            if ((spec.logX && !(p.x > 0)) || (spec.logY && !(p.y > 0)) || !std::isfinite(p.y))
                continue;
            pts.emplace_back(int(std::lround(ax.map(p.x))), int(std::lround(ay.map(p.y))));
        }
        if (s.line && pts.size() > 1)
            cv::polylines(img, pts, false, color, 2, cv::LINE_AA);
        for (const auto& p : pts)
            drawMarker(img, p, s.marker, s.size, color);
        if (!s.name.empty()) {
            const cv::Point at(width - right + 20, legendY);
            if (s.line)
                cv::line(img, at + cv::Point(-8, 0), at + cv::Point(8, 0), color, 2, cv::LINE_AA);
            drawMarker(img, at, s.marker == Marker::None ? Marker::Dot : s.marker,
                       std::min(s.size, 5), color);
            cv::putText(img, s.name, at + cv::Point(16, 5), font, 0.42, black, 1, cv::LINE_AA);
            legendY += 20;
        }
    }
    legendY += 10;
    for (const auto& note : spec.notes) {
        cv::putText(img, note, {width - right + 8, legendY}, font, 0.38, black, 1, cv::LINE_AA);
        legendY += 16;
    }
    if (!cv::imwrite(path.string(), img))
        throw Error("could not write " + path.string());
}

} // namespace keylight::bench
