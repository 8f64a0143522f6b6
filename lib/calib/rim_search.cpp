#include "calib/rim_search.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

#include "calib/outline_pixels.h"

namespace relume::calib::detail {

namespace {

// The rim profile is sampled every half pixel: fine enough for the parabolic peak fit, cheap
// enough for thousands of rays.
constexpr double kRayStep = 0.5;
constexpr double kRimBlur = 0.5;

// A rim point farther than this from the fitted curve belongs to another edge (a reflection
// inside the ball, the stand).
constexpr double kRimTolerance = 2.0;

// Rim candidates along each ray: the few strongest edges, since the strongest alone is often a
// reflection inside the ball where the rim itself has little contrast. Strongest first.
using RayCandidates = std::vector<std::vector<Eigen::Vector2d>>;

// How much a candidate at distance d supports a model: fully on it, fading to nothing at `tol`
// (a truncated quadratic, as in MSAC).
inline double support(double d, double tol) { return d < tol ? 1 - (d * d) / (tol * tol) : 0.0; }

// Per ray, the candidate closest to the model, when within `tol`.
template <class Model, class Dist>
std::vector<Eigen::Vector2d> pickPerRay(const RayCandidates& rays, const Model& m, Dist dist, double tol,
                                        std::vector<double>* residuals = nullptr,
                                        std::vector<char>* supported = nullptr) {
    std::vector<Eigen::Vector2d> pts;
    if (residuals) residuals->clear();
    if (supported) supported->assign(rays.size(), 0);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        double best = 0, bestDistance = 0;
        const Eigen::Vector2d* pick = nullptr;
        for (const auto& c : rays[i]) {
            const double d = dist(m, c);
            const double s = support(std::abs(d), tol);
            if (s > best) best = s, bestDistance = d, pick = &c;
        }
        if (!pick) continue;
        pts.push_back(*pick);
        if (residuals) residuals->push_back(bestDistance);
        if (supported) (*supported)[i] = 1;
    }
    return pts;
}

// How well a hypothesis explains the rays (to maximise), and the number of rays it explains.
template <class Model, class Dist>
double rimScore(const RayCandidates& rays, const Model& m, Dist dist, int& explained) {
    double score = 0;
    explained = 0;
    for (const auto& ray : rays) {
        double best = 0;
        for (const auto& c : ray) best = std::max(best, support(std::abs(dist(m, c)), kRimTolerance));
        score += best;
        explained += best > 0;
    }
    return score;
}

// RANSAC trials needed to draw, with 99% confidence, one all-rim sample of `size` points when a
// fraction `w` of the draws are rim points.
int trialsNeeded(double w, int size) {
    const double allGood = std::pow(std::clamp(w, 1e-3, 0.999), size);
    return static_cast<int>(std::ceil(std::log(0.01) / std::log1p(-allGood)));
}

// Reweighting rounds from a RANSAC hypothesis: refit on each ray's best inlier, then tighten the
// tolerance to the spread of their residuals.
template <class Model, class Dist, class Fit, class Check>
std::optional<Model> refineModel(const RayCandidates& rays, Model m, Dist dist, Fit fit, Check check,
                                 std::size_t minPoints, RobustFit& out) {
    double tol = kRimTolerance;
    std::vector<double> res;
    for (int round = 0; round < 8; ++round) {
        const auto pts = pickPerRay(rays, m, dist, tol);
        if (pts.size() < minPoints) break;
        const auto next = fit(pts);
        if (!next || !check(*next)) break;
        m = *next;
        pickPerRay(rays, m, dist, tol, &res);
        tol = inlierTolerance(res);
    }
    pickPerRay(rays, m, dist, tol, &res, &out.inliers);
    if (res.size() < minPoints) return std::nullopt;
    out.count = static_cast<int>(res.size());
    out.residual = rms(res);
    return m;
}

// RMS residual over the rays either model accepts, each residual capped at the tolerance: both
// models are judged on the same rays, and one cannot win by calling the other's support outliers.
template <class Model, class Dist>
double sharedResidual(const RayCandidates& rays, const std::vector<char>& a, const std::vector<char>& b,
                      const Model& m, Dist dist) {
    double s = 0;
    int n = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        if (!a[i] && !b[i]) continue;
        double best = 0, residual = kRimTolerance;
        for (const auto& c : rays[i]) {
            const double d = std::abs(dist(m, c));
            const double sc = support(d, kRimTolerance);
            if (sc > best) best = sc, residual = d;
        }
        s += residual * residual;
        ++n;
    }
    return n ? std::sqrt(s / n) : 0;
}

// Circle and ellipse by RANSAC on the same samples, each refined on its inliers; the ellipse wins
// only when it explains the shared rim points better by `ellipseGain` pixels RMS.
std::optional<RobustFit> fitRim(const RayCandidates& rays, const ShapePrior& prior, double ellipseGain) {
    std::vector<std::size_t> usable;
    for (std::size_t i = 0; i < rays.size(); ++i)
        if (!rays[i].empty()) usable.push_back(i);
    if (usable.size() < 5) return std::nullopt;
    std::mt19937 rng(12345);  // deterministic: the same photo gives the same outline
    std::uniform_int_distribution<std::size_t> pickRay(0, usable.size() - 1);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    // Candidates are sorted strongest first; draw the k-th with probability 2^-(k+1), so the
    // strong edges are tried most but weak rims (one code value in a dark photo) still are.
    auto pickCandidate = [&](const std::vector<Eigen::Vector2d>& ray) {
        std::size_t k = 0;
        for (double u = unit(rng); u < 0.5 && k + 1 < ray.size(); u *= 2) ++k;
        return ray[k];
    };
    std::optional<Circle> bestCircle;
    std::optional<Ellipse> bestEllipse;
    double circleScore = -1, ellipseScore = -1;
    int circleTrials = 300, ellipseTrials = 300;
    std::vector<Eigen::Vector2d> sample(5);
    const double usableRays = static_cast<double>(usable.size());
    for (int it = 0; it < std::max(circleTrials, ellipseTrials) && it < 300; ++it) {
        std::array<std::size_t, 5> idx{};
        for (std::size_t k = 0; k < idx.size(); ++k) {
            do idx[k] = usable[pickRay(rng)];
            while (std::find(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx[k]) !=
                   idx.begin() + static_cast<std::ptrdiff_t>(k));
            sample[k] = pickCandidate(rays[idx[k]]);
        }
        int explained = 0;
        if (it < circleTrials) {
            if (const auto c = circleThrough(sample[0], sample[1], sample[2]); c && plausible(prior, *c)) {
                const double score = rimScore(rays, *c, circleDistance, explained);
                if (score > circleScore) {
                    circleScore = score, bestCircle = c;
                    // Half the draws on a rim ray hit another of its candidates.
                    circleTrials = std::max(30, trialsNeeded(0.5 * explained / usableRays, 3));
                }
            }
        }
        if (it < ellipseTrials) {
            if (const auto e = directEllipse(sample); e && plausible(prior, *e)) {
                const double score = rimScore(rays, *e, ellipseSampson, explained);
                if (score > ellipseScore) {
                    ellipseScore = score, bestEllipse = e;
                    ellipseTrials = std::max(30, trialsNeeded(0.5 * explained / usableRays, 5));
                }
            }
        }
    }
    if (!bestCircle) return std::nullopt;

    RobustFit circle;
    const auto circleOk = [&](const Circle& k) { return plausible(prior, k); };
    const auto c = refineModel(rays, *bestCircle, circleDistance, geometricCircle, circleOk, 3, circle);
    if (!c) return std::nullopt;
    circle.circle = *c;
    // The refined circle is a fine start for a mildly elliptical rim, often better than the best
    // random ellipse.
    {
        const Ellipse fromCircle{c->c, c->r, c->r, 0};
        int explained = 0;
        if (!bestEllipse || rimScore(rays, fromCircle, ellipseSampson, explained) > ellipseScore)
            bestEllipse = fromCircle;
    }

    RobustFit ellipse;
    ellipse.isEllipse = true;
    const auto ellipseOk = [&](const Ellipse& e) { return plausible(prior, e); };
    const auto e = refineModel(rays, *bestEllipse, ellipseDistance, directEllipse, ellipseOk, 5, ellipse);
    if (!e) return circle;
    ellipse.ellipse = *e;
    const double rc = sharedResidual(rays, circle.inliers, ellipse.inliers, circle.circle, circleDistance);
    const double re = sharedResidual(rays, circle.inliers, ellipse.inliers, ellipse.ellipse, ellipseDistance);
    return rc - re >= ellipseGain ? ellipse : circle;
}

struct RayPeak {
    Eigen::Vector2d point{0, 0};
    double response = 0;
};

struct RayPeaks {
    // Outward bright to dark and dark to bright, strongest first.
    std::vector<RayPeak> falling, rising;
};

constexpr std::size_t kPeaksPerRay = 6;
// Edges weaker than this fraction of the ray's strongest, or of a typical rim edge of the photo,
// are texture or noise.
constexpr double kRayFloor = 0.2;
constexpr double kGlobalFloor = 0.1;

// The strongest edges of each polarity along a ray from `c` in direction `dir`, between the radii
// r0 and r1, in the boosted crop (coordinates of the full photo shifted by `origin`), each
// located to a fraction of a pixel by a parabola through the gradient peak.
RayPeaks searchRay(const cv::Mat& boosted, const cv::Mat& linear, const Eigen::Vector2d& origin,
                   const Eigen::Vector2d& c, const Eigen::Vector2d& dir, double r0, double r1, double noiseFloor) {
    RayPeaks out;
    // One extra sample either side for the central differences.
    const int n = static_cast<int>(std::ceil((r1 - r0) / kRayStep)) + 3;
    const auto count = static_cast<std::size_t>(n);
    std::vector<double> f(count), fl(count);
    std::vector<char> ok(count);
    for (int k = 0; k < n; ++k) {
        const double s = r0 + (k - 1) * kRayStep;
        const Eigen::Vector2d p = c + s * dir - origin;
        const auto u = static_cast<std::size_t>(k);
        ok[u] = sampleBilinear(boosted, p.x(), p.y(), f[u]) && sampleBilinear(linear, p.x(), p.y(), fl[u]);
    }
    std::vector<double> g(count, 0), gl(count, 0);
    std::vector<char> gok(count, 0);
    for (int k = 1; k + 1 < n; ++k) {
        const auto u = static_cast<std::size_t>(k);
        if (!ok[u - 1] || !ok[u + 1]) continue;
        g[u] = (f[u + 1] - f[u - 1]) / (2 * kRayStep);
        gl[u] = (fl[u + 1] - fl[u - 1]) / (2 * kRayStep);
        gok[u] = 1;
    }
    // Sub-sample position of a gradient peak by a parabola through it and its neighbours.
    auto vertex = [&](const std::vector<double>& grad, int k, double sign) {
        const auto u = static_cast<std::size_t>(k);
        const double gm = sign * grad[u - 1], g0 = sign * grad[u], gp = sign * grad[u + 1];
        const double denom = gm - 2 * g0 + gp;
        return k + (denom < 0 ? std::clamp(0.5 * (gm - gp) / denom, -0.5, 0.5) : 0.0);
    };
    auto isPeak = [&](const std::vector<double>& grad, int k, double sign) {
        const auto u = static_cast<std::size_t>(k);
        if (k < 2 || k + 2 >= n || !gok[u] || !gok[u - 1] || !gok[u + 1]) return false;
        const double gm = sign * grad[u - 1], g0 = sign * grad[u], gp = sign * grad[u + 1];
        return g0 > 0 && g0 >= gm && g0 > gp;
    };
    auto peaks = [&](double sign) {
        std::vector<RayPeak> found;
        for (int k = 2; k + 2 < n; ++k) {
            if (!isPeak(g, k, sign)) continue;
            // The gamma lifts faint edges for the search but moves a blurred edge's steepest
            // point towards its dark side; the edge is placed at the linear profile's steepest
            // point, the middle of the blur, within a pixel and a half of the boosted one.
            double position = vertex(g, k, sign);
            int best = -1;
            for (int j = std::max(2, k - 3); j <= std::min(n - 3, k + 3); ++j)
                if (isPeak(gl, j, sign) && (best < 0 || std::abs(j - k) < std::abs(best - k))) best = j;
            if (best >= 0) position = vertex(gl, best, sign);
            const double s = r0 + (position - 1) * kRayStep;
            found.push_back({c + s * dir, sign * g[static_cast<std::size_t>(k)]});
        }
        std::sort(found.begin(), found.end(), [](const RayPeak& a, const RayPeak& b) { return a.response > b.response; });
        // Edges far weaker than the ray's strongest are texture or noise (but a dark sphere's rim can
        // be a single code value next to a strong reflection inside the ball).
        const double floor = std::max(noiseFloor, found.empty() ? 0 : kRayFloor * found.front().response);
        std::erase_if(found, [&](const RayPeak& q) { return q.response < floor; });
        if (found.size() > kPeaksPerRay) found.resize(kPeaksPerRay);
        return found;
    };
    out.falling = peaks(-1);
    out.rising = peaks(+1);
    return out;
}

}  // namespace

cv::Rect cropAround(const SphereOutline& guess, double window, cv::Size size) {
    const double rMax = std::max({guess.radius, guess.a, guess.b}) + window;
    const int margin = 4;  // for the blur
    const cv::Rect want(static_cast<int>(std::floor(guess.center.x() - rMax)) - margin,
                        static_cast<int>(std::floor(guess.center.y() - rMax)) - margin,
                        static_cast<int>(std::ceil(2 * rMax)) + 2 * margin + 1,
                        static_cast<int>(std::ceil(2 * rMax)) + 2 * margin + 1);
    return want & cv::Rect(0, 0, size.width, size.height);
}

RimCrop makeCrop(const cv::Mat& photo, cv::Rect roi) {
    RimCrop crop;
    crop.roi = roi;
    if (roi.width < 8 || roi.height < 8) return crop;
    crop.boosted = brightness(photo(roi));
    // The quantile of the crop sits in the sphere's body: its highlight is clipped to the body's
    // level and does not outshine the rim.
    if (!boostInPlace(crop.boosted, 0.95, &crop.linear)) return crop;
    // Against pixel noise; the rim of a sphere of radius R moves by only σ²/2R under this blur.
    cv::GaussianBlur(crop.boosted, crop.boosted, cv::Size(0, 0), kRimBlur);
    cv::GaussianBlur(crop.linear, crop.linear, cv::Size(0, 0), kRimBlur);
    // A rim edge stands out of the noise: its gradient (a difference across one pixel) is above
    // four standard deviations of the noise's.
    crop.noiseFloor = 4 * std::sqrt(2.0) * noiseSigma(crop.boosted);
    crop.ok = true;
    return crop;
}

RimSearch searchRim(const RimCrop& crop, cv::Size photoSize, const SphereOutline& guess, double window,
                    const SphereDetectOptions& options) {
    RimSearch out;
    if (!crop.ok) return out;
    const Eigen::Vector2d origin(crop.roi.x, crop.roi.y);
    const cv::Size photo = photoSize;

    std::vector<RayPeaks> peaks;
    peaks.reserve(kRays);
    for (int i = 0; i < kRays; ++i) {
        const double theta = 2 * kPi * (i + 0.5) / kRays;
        const Eigen::Vector2d dir(std::cos(theta), std::sin(theta));
        const double r = radiusAlong(guess, theta);
        const double r0 = std::max(1.0, r - window), r1 = r + window;
        // A ray whose window leaves the photo cannot tell the rim from the border: skip it (and
        // stay a pixel inside, where the blur invents nothing).
        const Eigen::Vector2d end = guess.center + r1 * dir;
        if (end.x() < 1 || end.y() < 1 || end.x() > photo.width - 2 || end.y() > photo.height - 2) continue;
        peaks.push_back(searchRay(crop.boosted, crop.linear, origin, guess.center, dir, r0, r1, crop.noiseFloor));
    }
    out.rays = static_cast<int>(peaks.size());
    if (peaks.size() < 12) return out;

    // Candidates of each polarity, and of both (a chrome ball can be darker than the background on
    // one side and brighter on the other). On rays where the rim has no contrast at all the peaks
    // are noise: far weaker than the rim's typical response.
    auto collect = [&](int mode) {
        std::vector<std::vector<RayPeak>> lists;
        std::vector<double> strongest;
        for (const auto& p : peaks) {
            std::vector<RayPeak> l;
            if (mode != 1) l.insert(l.end(), p.falling.begin(), p.falling.end());
            if (mode != 0) l.insert(l.end(), p.rising.begin(), p.rising.end());
            std::sort(l.begin(), l.end(), [](const RayPeak& a, const RayPeak& b) { return a.response > b.response; });
            if (l.size() > kPeaksPerRay + 2) l.resize(kPeaksPerRay + 2);
            strongest.push_back(l.empty() ? 0 : l.front().response);
            lists.push_back(std::move(l));
        }
        std::vector<double> sorted = strongest;
        std::sort(sorted.begin(), sorted.end());
        const double typical = sorted[sorted.size() * 3 / 4];
        RayCandidates rays(lists.size());
        if (!(typical > 0)) return std::pair(std::move(rays), 0.0);
        for (std::size_t i = 0; i < lists.size(); ++i)
            for (const auto& q : lists[i])
                if (q.response >= kGlobalFloor * typical) rays[i].push_back(q.point);
        return std::pair(std::move(rays), median(strongest));
    };
    const auto [falling, fallingMedian] = collect(0);
    const auto [rising, risingMedian] = collect(1);
    // The polarity with the larger median response is the rim's; both together win only when they
    // explain clearly more rays.
    const ShapePrior prior = shapePrior(guess, photo);
    out.fit = fitRim(fallingMedian >= risingMedian ? falling : rising, prior, options.ellipseGain);
    if (out.fit && out.fit->count > 0.85 * out.rays) return out;
    auto mixedFit = fitRim(collect(2).first, prior, options.ellipseGain);
    if (mixedFit && (!out.fit || mixedFit->count > 1.15 * out.fit->count)) out.fit = std::move(mixedFit);
    return out;
}

}  // namespace relume::calib::detail
