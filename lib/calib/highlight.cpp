#include "calib/highlight.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>
#include <vector>

namespace relume::calib {

const char* detectionStatusName(DetectionStatus s) {
    switch (s) {
        case DetectionStatus::Ok: return "ok";
        case DetectionStatus::Doubtful: return "doubtful";
        case DetectionStatus::Failed: return "failed";
    }
    return "failed";
}

cv::Rect outlineBounds(const SphereOutline& o, cv::Size image, int margin) {
    const double r = std::max({o.radius, o.a, o.b}) + margin;
    const int x0 = static_cast<int>(std::floor(o.center.x() - r)), y0 = static_cast<int>(std::floor(o.center.y() - r));
    const int x1 = static_cast<int>(std::ceil(o.center.x() + r)), y1 = static_cast<int>(std::ceil(o.center.y() + r));
    return cv::Rect(cv::Point(x0, y0), cv::Point(x1 + 1, y1 + 1)) & cv::Rect(0, 0, image.width, image.height);
}

namespace {

struct Blob {
    double peak = 0, weight = 0, sx = 0, sy = 0;
    int area = 0;
    bool clipped = false;
    Eigen::Vector2d centroid() const { return {sx / weight, sy / weight}; }
};

// The blob's centroid with its halo: the blob grown by two pixels, each pixel weighted by its
// excess over the local background (the ring around it). The halo's partly covered pixels carry
// the sub-pixel position that the threshold's hard edge (and clipping) would throw away.
std::optional<Eigen::Vector2d> refinedCentroid(const cv::Mat& lum, const cv::Mat& inside, const cv::Mat& blob,
                                               cv::Point origin) {
    cv::Mat grown, ring;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5));
    cv::dilate(blob, grown, kernel);
    cv::dilate(grown, ring, kernel);
    grown &= inside;
    ring = ring & ~grown & inside;
    std::vector<float> around;
    for (int y = 0; y < lum.rows; ++y)
        for (int x = 0; x < lum.cols; ++x)
            if (ring.at<std::uint8_t>(y, x)) around.push_back(lum.at<float>(y, x));
    if (around.size() < 8) return std::nullopt;
    std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
    const double local = around[around.size() / 2];
    // Noise floor from the ring's spread (median absolute deviation).
    std::vector<float> dev;
    for (float v : around) dev.push_back(std::abs(v - static_cast<float>(local)));
    std::nth_element(dev.begin(), dev.begin() + dev.size() / 2, dev.end());
    const double floor = local + 2.0 * 1.4826 * dev[dev.size() / 2];
    double w = 0, sx = 0, sy = 0;
    for (int y = 0; y < lum.rows; ++y)
        for (int x = 0; x < lum.cols; ++x) {
            if (!grown.at<std::uint8_t>(y, x)) continue;
            const double v = lum.at<float>(y, x) - floor;
            if (v <= 0) continue;
            w += v;
            sx += v * (origin.x + x);
            sy += v * (origin.y + y);
        }
    if (!(w > 0)) return std::nullopt;
    return Eigen::Vector2d(sx / w, sy / w);
}

}  // namespace

Highlight detectHighlight(const cv::Mat& photo, const SphereOutline& outline, const HighlightOptions& o,
                          cv::Point origin) {
    CV_Assert(photo.type() == CV_32FC3);
    Highlight h;
    const cv::Rect full = outlineBounds(outline, {origin.x + photo.cols, origin.y + photo.rows}) &
                          cv::Rect(origin.x, origin.y, photo.cols, photo.rows);
    if (full.empty()) {
        h.message = "the sphere's outline is outside the photo";
        return h;
    }
    const cv::Rect local = full - origin;
    // Luminance inside the outline (without the rim band), lightly smoothed against noise.
    cv::Mat lum(local.size(), CV_32F, cv::Scalar(0)), inside(local.size(), CV_8U, cv::Scalar(0));
    const double margin = -o.rimMargin * outline.radius;
    std::vector<float> values;
    bool anyClipped = false;
    for (int y = 0; y < local.height; ++y) {
        const auto* src = photo.ptr<cv::Vec3f>(local.y + y) + local.x;
        for (int x = 0; x < local.width; ++x) {
            const Eigen::Vector2d p(full.x + x, full.y + y);
            if (!outline.contains(p, margin)) continue;
            const cv::Vec3f& c = src[x];
            lum.at<float>(y, x) = 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
            inside.at<std::uint8_t>(y, x) = 255;
            anyClipped |= std::max({c[0], c[1], c[2]}) >= o.saturation;
            values.push_back(lum.at<float>(y, x));
        }
    }
    if (values.size() < 20) {
        h.message = "the sphere covers too few pixels to find a highlight";
        return h;
    }
    cv::Mat smooth;
    cv::GaussianBlur(lum, smooth, cv::Size(3, 3), 0.8);
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    h.background = values[values.size() / 2];
    double peak = 0;
    cv::Point peakAt;
    cv::minMaxLoc(smooth, nullptr, &peak, nullptr, &peakAt, inside);
    h.peak = peak;
    if (peak < o.darkPeak) {
        h.message = "the photo is too dark: no light reaches the sphere (check the exposure or the lamp)";
        return h;
    }
    const double contrast = peak - h.background;
    if (contrast < o.minContrast) {
        h.message = "no highlight brighter than the sphere's background";
        return h;
    }
    // Blobs above the threshold, each with its intensity-weighted centroid (clipped pixels all
    // weigh the same, so a clipped blob's centroid is the middle of its clipped area).
    const double t = h.background + o.threshold * contrast;
    cv::Mat above = (smooth > t) & inside;
    cv::Mat labels;
    const int n = cv::connectedComponents(above, labels, 8, CV_32S);
    std::vector<Blob> blobs(n);
    for (int y = 0; y < local.height; ++y)
        for (int x = 0; x < local.width; ++x) {
            const int id = labels.at<int>(y, x);
            if (id == 0) continue;
            Blob& b = blobs[id];
            const double w = lum.at<float>(y, x) - t;
            if (w <= 0) continue;
            b.weight += w;
            b.sx += w * (full.x + x);
            b.sy += w * (full.y + y);
            b.peak = std::max(b.peak, static_cast<double>(smooth.at<float>(y, x)));
            ++b.area;
            const cv::Vec3f& c = photo.at<cv::Vec3f>(local.y + y, local.x + x);
            b.clipped |= std::max({c[0], c[1], c[2]}) >= o.saturation;
        }
    blobs.erase(blobs.begin());  // the background label
    blobs.erase(std::remove_if(blobs.begin(), blobs.end(), [](const Blob& b) { return b.weight <= 0; }), blobs.end());
    if (blobs.empty()) {
        h.message = "no highlight brighter than the sphere's background";
        return h;
    }
    std::vector<int> order(blobs.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
        return blobs[a].peak != blobs[b].peak ? blobs[a].peak > blobs[b].peak : blobs[a].weight > blobs[b].weight;
    });
    {
        std::vector<Blob> sorted;
        std::vector<int> labelOf;
        for (int i : order) sorted.push_back(blobs[i]), labelOf.push_back(i + 1);
        blobs = std::move(sorted);
        order = std::move(labelOf);  // order[k]: the component label of blobs[k]
    }
    const Blob& best = blobs.front();
    h.pixel = refinedCentroid(lum, inside, labels == order.front(), full.tl()).value_or(best.centroid());
    h.clipped = best.clipped || (anyClipped && best.peak >= o.saturation);
    h.status = DetectionStatus::Ok;
    // How sure: contrast over the background, and how far the best stands out from a rival.
    double rival = 0;
    for (std::size_t i = 1; i < blobs.size(); ++i) {
        const double share = (blobs[i].peak - h.background) / contrast;
        if (share < o.rivalRatio) continue;
        const double distance = (blobs[i].centroid() - h.pixel).norm();
        if (distance < 0.05 * outline.radius) continue;  // the same highlight, split by noise
        rival = std::max(rival, share);
        if (h.status == DetectionStatus::Ok) {
            std::ostringstream m;
            m << "two candidate highlights " << std::lround(distance) << " px apart (a second lamp, a window or a bright spot on the sphere?)";
            h.message = m.str();
            h.status = DetectionStatus::Doubtful;
        }
    }
    const double sphereArea = std::acos(-1.0) * outline.a * std::max(outline.b, 1e-9);
    h.areaFraction = best.area / sphereArea;
    if (h.status == DetectionStatus::Ok && best.area > o.maxAreaFraction * sphereArea) {
        h.status = DetectionStatus::Doubtful;
        h.message = "the brightest region covers " + std::to_string(std::lround(100.0 * best.area / sphereArea)) +
                    "% of the sphere: a broad source or a white reflection, not a point light";
    }
    const double rimDistance = outline.contains(h.pixel, -0.06 * outline.radius) ? 0 : 1;
    if (h.status == DetectionStatus::Ok && rimDistance > 0) {
        h.status = DetectionStatus::Doubtful;
        h.message = "the highlight is at the sphere's rim: the light is almost behind the sphere";
    }
    h.confidence = std::clamp(contrast / std::max(peak, 1e-9), 0.0, 1.0) * (1.0 - rival);
    if (h.status == DetectionStatus::Doubtful) h.confidence = std::min(h.confidence, 0.5);
    return h;
}

bool looksLikeMirrorBall(const cv::Mat& photo, const SphereOutline& outline, const HighlightOptions& options) {
    const Highlight h = detectHighlight(photo, outline, options);
    // No highlight at all (a dark photo, a light behind) says nothing against a mirror.
    if (h.status == DetectionStatus::Failed) return true;
    return h.areaFraction <= options.maxAreaFraction;
}

}  // namespace relume::calib
