#include "calib/sphere_outline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <utility>

#include "calib/conic_fit.h"
#include "calib/outline_pixels.h"
#include "calib/rim_search.h"

namespace relume::calib {

// The helpers (pixel statistics, fits, rim search) live in detail, in files of their own; this
// file assembles them into the API and names them unqualified, as when they lived here.
using namespace detail;

namespace {

// printf-style formatting for messages (GCC 12's library has no std::format).
[[gnu::format(printf, 1, 2)]] std::string format(const char* f, ...) {
    char buf[512];
    va_list args;
    va_start(args, f);
    std::vsnprintf(buf, sizeof buf, f, args);
    va_end(args);
    return buf;
}

bool isFiniteOutline(const SphereOutline& o) {
    return o.center.allFinite() && std::isfinite(o.radius) && o.radius > 0 &&
           (!o.isEllipse || (std::isfinite(o.a) && std::isfinite(o.b) && o.a > 0 && o.b > 0));
}

// Half extents of the outline's bounding box.
Eigen::Vector2d halfExtent(const SphereOutline& o, double margin = 0) {
    if (!o.isEllipse) return Eigen::Vector2d::Constant(o.radius + margin);
    const double a = o.a + margin, b = o.b + margin, c = std::cos(o.angle), s = std::sin(o.angle);
    return {std::sqrt(a * a * c * c + b * b * s * s), std::sqrt(a * a * s * s + b * b * c * c)};
}

// True when the outline reaches the outermost pixels (or beyond): no background is seen there.
bool touchesBorder(const SphereOutline& o, cv::Size size, double tolerance = 0) {
    const Eigen::Vector2d e = halfExtent(o);
    return o.center.x() - e.x() < 0.5 - tolerance || o.center.y() - e.y() < 0.5 - tolerance ||
           o.center.x() + e.x() > size.width - 1.5 + tolerance ||
           o.center.y() + e.y() > size.height - 1.5 + tolerance;
}

// Rays of the rim search whose rim point lies inside the photo.
int visibleRays(const SphereOutline& o, cv::Size size) {
    int n = 0;
    for (int i = 0; i < kRays; ++i) {
        const double theta = 2 * kPi * (i + 0.5) / kRays;
        const Eigen::Vector2d p = o.center + radiusAlong(o, theta) * Eigen::Vector2d(std::cos(theta), std::sin(theta));
        n += p.x() >= 1 && p.y() >= 1 && p.x() <= size.width - 2 && p.y() <= size.height - 2;
    }
    return n;
}

std::string describe(const SphereOutline& o) {
    return format("at (%.0f, %.0f), radius %.1f px", o.center.x(), o.center.y(), o.radius);
}

}  // namespace

// ---------------------------------------------------------------------------------------------

// SphereOutline::contains lives with the type, in model/sphere_outline.cpp.

void drawOutlineMask(cv::Mat& mask, const SphereOutline& outline, double margin) {
    if (mask.empty() || mask.type() != CV_8UC1 || !isFiniteOutline(outline)) return;
    // A per-pixel test over the bounding box, so that the mask agrees exactly with contains().
    const Eigen::Vector2d e = halfExtent(outline, margin);
    const int x0 = std::max(0, static_cast<int>(std::floor(outline.center.x() - e.x())));
    const int x1 = std::min(mask.cols - 1, static_cast<int>(std::ceil(outline.center.x() + e.x())));
    const int y0 = std::max(0, static_cast<int>(std::floor(outline.center.y() - e.y())));
    const int y1 = std::min(mask.rows - 1, static_cast<int>(std::ceil(outline.center.y() + e.y())));
    for (int y = y0; y <= y1; ++y) {
        auto* row = mask.ptr<std::uint8_t>(y);
        for (int x = x0; x <= x1; ++x)
            if (outline.contains(Eigen::Vector2d(x, y), margin)) row[x] = 255;
    }
}

Expected<SphereOutline> fitOutline(const std::vector<Eigen::Vector2d>& rimPoints, bool ellipse) {
    const std::size_t needed = ellipse ? 5 : 3;
    const char* shape = ellipse ? "an ellipse" : "a circle";
    if (rimPoints.size() < needed)
        return fail(format("%s needs at least %zu rim points, got %zu: click more points around the "
                           "sphere's edge", shape, needed, rimPoints.size()));
    for (const auto& p : rimPoints)
        if (!p.allFinite()) return fail("a rim point has non-finite coordinates");
    // Coincident clicks add no information; with too few distinct points the fit is undetermined.
    std::vector<Eigen::Vector2d> pts;
    for (const auto& p : rimPoints) {
        const bool duplicate = std::any_of(pts.begin(), pts.end(), [&](const Eigen::Vector2d& q) {
            return (p - q).norm() <= 1e-6 * (1 + p.norm());
        });
        if (!duplicate) pts.push_back(p);
    }
    if (pts.size() < needed)
        return fail(format("%s needs at least %zu distinct rim points, got %zu (some points coincide)",
                           shape, needed, pts.size()));
    if (!kasaCircle(pts))
        return fail(format("the %zu rim points lie on a straight line: no %s passes through them — "
                           "spread the points around the sphere's edge", pts.size(),
                           ellipse ? "ellipse" : "circle"));
    if (!ellipse) {
        const auto c = geometricCircle(pts);
        if (!c) return fail("the rim points fit no circle: spread them around the sphere's edge");
        std::vector<double> res;
        for (const auto& p : pts) res.push_back(circleDistance(*c, p));
        auto o = SphereOutline::circle(c->c, c->r);
        o.rimResidual = rms(res);
        o.rimPoints = static_cast<int>(pts.size());
        return o;
    }
    const auto e = directEllipse(pts);
    if (!e) return fail("the rim points fit no ellipse: spread them around the sphere's edge");
    RobustFit f;
    f.isEllipse = true;
    f.ellipse = *e;
    std::vector<double> res;
    for (const auto& p : pts) res.push_back(ellipseDistance(*e, p));
    f.residual = rms(res);
    f.count = static_cast<int>(pts.size());
    return toOutline(f);
}

namespace {

// refineOutline, giving up after the first round when fewer than `minSupport` of the rays found
// the rim (the coarse search proposes many circles that are not spheres).
Expected<SphereOutline> refine(const cv::Mat& photo, const SphereOutline& rough,
                               const SphereDetectOptions& options, double minSupport) {
    if (photo.empty()) return fail("the photo is empty");
    if (photo.channels() != 1 && photo.channels() != 3 && photo.channels() != 4)
        return fail("the photo must be RGB or grey");
    SphereOutline guess = rough;
    if (!guess.isEllipse) guess.a = guess.b = guess.radius, guess.angle = 0;
    if (!isFiniteOutline(guess)) return fail("the rough sphere outline has no valid radius");
    const std::string where = format("around (%.0f, %.0f)", rough.center.x(), rough.center.y());
    // Two rounds: the first within ±25% of the rough radius from the rough centre, the second in a
    // narrow window around the first fit (rays from the true centre cross the rim squarely).
    RimCrop crop;
    for (int pass = 0; pass < 2; ++pass) {
        // (Never narrower than 3 px: a coarse radius is good to a couple of pixels at best.)
        const double window = std::max(3.0, (pass == 0 ? 0.25 : 0.08) * guess.radius);
        // The second round reuses the first's crop when it covers it (it usually does).
        const cv::Rect need = cropAround(guess, window, photo.size());
        if (!crop.ok || (need & crop.roi) != need) crop = makeCrop(photo, need);
        const RimSearch s = searchRim(crop, photo.size(), guess, window, options);
        if (!s.fit) {
            if (s.rays < 12)
                return fail(format("the sphere %s lies (almost) entirely outside the photo", where.c_str()));
            return fail(format("no clear sphere rim %s: the edge is not visible against the background",
                               where.c_str()));
        }
        const SphereOutline next = toOutline(*s.fit);
        if (!isFiniteOutline(next) || s.fit->count < std::max(12, kRays / 8) ||
            s.fit->count < minSupport * s.rays)
            return fail(format("no clear sphere rim %s: too few rim points (%d)", where.c_str(), s.fit->count));
        guess = next;
    }
    return guess;
}

}  // namespace

Expected<SphereOutline> refineOutline(const cv::Mat& photo, const SphereOutline& rough,
                                      const SphereDetectOptions& options) {
    return refine(photo, rough, options, 0.0);
}

Expected<std::vector<SphereOutline>> detectSpheres(const cv::Mat& photo, const SphereDetectOptions& options) {
    if (photo.empty()) return fail("no sphere found: the photo is empty");
    if (photo.channels() != 1 && photo.channels() != 3 && photo.channels() != 4)
        return fail("the photo must be RGB or grey");
    const cv::Size size = photo.size();
    const double scale = std::min(1.0, options.workingSize / static_cast<double>(std::max(size.width, size.height)));
    cv::Mat small;
    if (scale < 1) {
        const cv::Size ws(std::max(1, static_cast<int>(std::lround(size.width * scale))),
                          std::max(1, static_cast<int>(std::lround(size.height * scale))));
        cv::resize(photo, small, ws, 0, 0, cv::INTER_AREA);
    } else {
        small = photo;
    }
    const double sx = small.cols / static_cast<double>(size.width);
    const double sy = small.rows / static_cast<double>(size.height);
    const double s = 0.5 * (sx + sy);
    cv::Mat lum = luminance(small);
    // Blurred before the boost, so that noise averages out while it is still zero-mean.
    cv::GaussianBlur(lum, lum, cv::Size(0, 0), 1.0);
    if (!boostInPlace(lum, 0.995))
        return fail("no sphere found: the photo is black — check the exposure and that the chrome "
                    "sphere is in the frame");
    cv::Mat gray;
    lum.convertTo(gray, CV_8U, 255.0);

    const double maxRadius = options.maxRadiusFraction * std::min(size.width, size.height);
    const double minRw = std::max(3.0, 0.4 * options.minRadius * s);
    const double maxRw = std::max(minRw + 2, 1.1 * maxRadius * s);
    // Padding lets the search see spheres whose centre is near or past the border, so that they
    // are reported as partly outside rather than not found.
    const int pad = static_cast<int>(std::ceil(0.5 * maxRw));
    cv::copyMakeBorder(gray, gray, pad, pad, pad, pad, cv::BORDER_REPLICATE);

    std::vector<SphereOutline> accepted;
    std::optional<SphereOutline> partlyOutside, tooSmall;
    std::vector<SphereOutline> tried;

    auto consider = [&](const SphereOutline& roughOutline) {
        // Hough finds the same sphere in several passes; refine each place once.
        for (const auto& t : tried)
            if ((t.center - roughOutline.center).norm() < 0.3 * std::max(t.radius, roughOutline.radius) &&
                std::abs(t.radius - roughOutline.radius) < 0.3 * std::max(t.radius, roughOutline.radius))
                return;
        tried.push_back(roughOutline);
        // Inside a sphere already found is the same sphere again, or a reflection in it.
        for (const auto& a : accepted)
            if (a.contains(roughOutline.center)) return;
        auto refined = refine(photo, roughOutline, options, 0.3);
        if (!refined) return;
        const SphereOutline& o = *refined;
        // The refinement must stay on the sphere that the coarse search saw.
        if ((o.center - roughOutline.center).norm() > 0.35 * roughOutline.radius ||
            std::abs(o.radius - roughOutline.radius) > 0.35 * roughOutline.radius)
            return;
        // Support counts against the rays that can see the rim: a sphere partly outside the frame
        // is verified on its visible part before it is reported as such.
        const int visible = visibleRays(o, size);
        if (visible < 12) return;
        const double support = o.rimPoints / static_cast<double>(visible);
        const double maxResidual = std::max(0.5, 0.005 * o.radius);
        if (o.rimResidual > maxResidual || support < 0.3) return;
        if (touchesBorder(o, size)) {
            partlyOutside = o;
            return;
        }
        if (o.radius < options.minRadius) {
            if (!tooSmall || o.radius > tooSmall->radius) tooSmall = o;
            return;
        }
        if (o.radius > 1.05 * maxRadius) return;
        accepted.push_back(o);
    };

    // Strict settings first; looser ones only when they found nothing: dim rims give weak edges,
    // and a ball against a dark floor shows only its upper half.
    const std::array<std::pair<double, double>, 3> passes{{{300, 0.8}, {150, 0.7}, {75, 0.55}}};
    // Edge thresholds stay well above the noise's gradients (Scharr, as the ALT search uses).
    double edgeNoise = 0;
    {
        cv::Mat dx, dy, magnitude;
        cv::Scharr(gray, dx, CV_32F, 1, 0);
        cv::Scharr(gray, dy, CV_32F, 0, 1);
        cv::magnitude(dx, dy, magnitude);
        edgeNoise = quantile(magnitude, 0.5);
    }
    for (const auto& [cannyBase, perfectness] : passes) {
        const double canny = std::max(cannyBase, 6 * edgeNoise);
        std::vector<cv::Vec3f> circles;
        cv::HoughCircles(gray, circles, cv::HOUGH_GRADIENT_ALT, 1.5, std::max(4.0, 2 * minRw), canny, perfectness,
                         static_cast<int>(std::floor(minRw)), static_cast<int>(std::ceil(maxRw)));
        if (circles.empty())
            cv::HoughCircles(gray, circles, cv::HOUGH_GRADIENT, 1.0, std::max(4.0, 2 * minRw), canny / 2,
                             std::max(10.0, 0.5 * minRw), static_cast<int>(std::floor(minRw)),
                             static_cast<int>(std::ceil(maxRw)));
        const std::size_t limit = std::min<std::size_t>(circles.size(), 16);
        for (std::size_t i = 0; i < limit; ++i) {
            const Eigen::Vector2d cw(circles[i][0] - pad, circles[i][1] - pad);
            const Eigen::Vector2d c((cw.x() + 0.5) / sx - 0.5, (cw.y() + 0.5) / sy - 0.5);
            consider(SphereOutline::circle(c, circles[i][2] / s));
        }
        if (!accepted.empty()) break;
    }

    if (accepted.empty()) {
        if (partlyOutside)
            return fail(format("the sphere %s is partly outside the frame — reframe so that the whole "
                               "sphere is visible", describe(*partlyOutside).c_str()));
        if (tooSmall)
            return fail(format("the sphere %s is smaller than the minimum radius of %.0f px — move "
                               "the camera closer or use a larger sphere", describe(*tooSmall).c_str(),
                               options.minRadius));
        return fail("no sphere found: no round chrome ball stands out against the background — check "
                    "that the whole sphere is in the frame and in focus");
    }
    // Best first: the most rim support, then the smallest residual; overlapping outlines are the
    // same sphere found twice, so only the best of them stays.
    auto score = [](const SphereOutline& o) { return o.rimPoints / (1.0 + o.rimResidual); };
    std::sort(accepted.begin(), accepted.end(),
              [&](const SphereOutline& l, const SphereOutline& r) { return score(l) > score(r); });
    std::vector<SphereOutline> out;
    for (const auto& o : accepted) {
        // A smaller outline around a point inside a larger one is a reflection in that ball.
        const bool reflection = std::any_of(accepted.begin(), accepted.end(), [&](const SphereOutline& k) {
            return k.radius > o.radius && k.contains(o.center);
        });
        const bool overlaps = std::any_of(out.begin(), out.end(), [&](const SphereOutline& k) {
            return (k.center - o.center).norm() < k.radius + o.radius;
        });
        if (!reflection && !overlaps) out.push_back(o);
        if (static_cast<int>(out.size()) >= std::max(1, options.maxSpheres)) break;
    }
    return out;
}

}  // namespace relume::calib
