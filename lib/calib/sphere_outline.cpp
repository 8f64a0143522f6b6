#include "calib/sphere_outline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

namespace relume::calib {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kRays = 360;
// The rim profile is sampled every half pixel: fine enough for the parabolic peak fit, cheap
// enough for thousands of rays.
constexpr double kRayStep = 0.5;
constexpr double kRimBlur = 0.5;

// printf-style formatting for messages (GCC 12's library has no std::format).
[[gnu::format(printf, 1, 2)]] std::string format(const char* f, ...) {
    char buf[512];
    va_list args;
    va_start(args, f);
    std::vsnprintf(buf, sizeof buf, f, args);
    va_end(args);
    return buf;
}

// ---------------------------------------------------------------------------------------------
// Pixels

// Rec. 709 luminance of a linear photo (R, G, B order), as CV_32F. Integer photos are taken as
// linear and scaled to [0, 1]; only the relative brightness matters here.
cv::Mat luminance(const cv::Mat& photo) {
    cv::Mat f;
    if (photo.depth() == CV_32F) {
        f = photo;
    } else {
        const double scale = photo.depth() == CV_8U ? 1.0 / 255 : photo.depth() == CV_16U ? 1.0 / 65535 : 1.0;
        photo.convertTo(f, CV_32F, scale);
    }
    cv::Mat y;
    if (f.channels() == 1) {
        y = f.clone();
    } else if (f.channels() == 3) {
        cv::transform(f, y, cv::Matx13f(0.2126f, 0.7152f, 0.0722f));
    } else {
        cv::transform(f, y, cv::Matx14f(0.2126f, 0.7152f, 0.0722f, 0.0f));
    }
    return y;
}

// The brightest channel of a linear photo, as CV_32F. The rim of a chrome ball often differs from
// the background by one code value in one channel only (a coloured reflection at grazing
// incidence); luminance weights such an edge down until it hides in the shoulder of a stronger
// reflection edge next to it, the brightest channel keeps it.
cv::Mat brightness(const cv::Mat& photo) {
    if (photo.channels() == 1) return luminance(photo);
    cv::Mat f;
    if (photo.depth() == CV_32F) {
        f = photo;
    } else {
        const double scale = photo.depth() == CV_8U ? 1.0 / 255 : photo.depth() == CV_16U ? 1.0 / 65535 : 1.0;
        photo.convertTo(f, CV_32F, scale);
    }
    std::vector<cv::Mat> channels;
    cv::split(f, channels);
    cv::Mat v = cv::max(channels[0], channels[1]);
    cv::max(v, channels[2], v);
    return v;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

// The q-quantile of a float image; large images are subsampled (a quantile needs no more).
float quantile(const cv::Mat& img, double q) {
    const std::size_t total = img.total();
    const std::size_t stride = std::max<std::size_t>(1, total / 250000);
    std::vector<float> v;
    v.reserve(total / stride + 1);
    std::size_t i = 0;
    for (int y = 0; y < img.rows; ++y) {
        const float* row = img.ptr<float>(y);
        for (int x = 0; x < img.cols; ++x, ++i)
            if (i % stride == 0) v.push_back(row[x]);
    }
    if (v.empty()) return 0;
    const auto k = static_cast<std::ptrdiff_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
}

// Pixel noise of a float image: the MAD of differences between horizontal neighbours (edges are
// too rare to move the median), as a standard deviation.
double noiseSigma(const cv::Mat& img) {
    std::vector<double> d;
    const int step = std::max(1, static_cast<int>(std::sqrt(img.total() / 100000.0)));
    for (int y = 0; y < img.rows; y += step) {
        const float* row = img.ptr<float>(y);
        for (int x = 0; x + 1 < img.cols; x += step) d.push_back(std::abs(row[x + 1] - row[x]));
    }
    return 1.4826 * median(std::move(d)) / std::sqrt(2.0);
}

// Chrome spheres photographed for light calibration are exposed for the highlight, so the body and
// the rim sit a few codes above black. Normalising by a high quantile (clipping the highlight) and
// applying a display gamma lifts the faint rim to a contrast the edge search can use. Below three
// times the noise the curve is linear: a pure power law has infinite gain at black and would turn
// sensor noise in the background into edges. `linear`, when given, receives the normalised image
// before the gamma. Returns false when the image is black.
bool boostInPlace(cv::Mat& lum, double q, cv::Mat* linear = nullptr) {
    constexpr double gamma = 1.0 / 2.2;
    double maxValue = 0;
    cv::minMaxLoc(lum, nullptr, &maxValue);
    if (!(maxValue > 0)) return false;
    const double noise = noiseSigma(lum);
    // Never normalise by less than 20 × the noise: in a dark frame with a small sphere the quantile
    // is noise, and stretching it to full scale would make every pixel an edge.
    double p = std::max<double>(quantile(lum, q), 20 * noise);
    if (!(p > 1e-3 * maxValue)) p = maxValue;  // a small sphere in a black, noise-free frame
    const double toe = std::min(0.5, 3 * noise / p);
    cv::Mat x = lum * (1.0 / p);
    cv::min(x, 1.0, x);
    cv::max(x, 0.0, x);
    cv::pow(x, gamma, lum);
    if (toe > 0) {
        const cv::Mat straight = x * (std::pow(toe, gamma) / toe);
        straight.copyTo(lum, x < toe);
    }
    if (linear) *linear = x;
    return true;
}

// Bilinear sample of a CV_32F image; false outside the pixel centres.
bool sampleBilinear(const cv::Mat& img, double x, double y, double& value) {
    if (!(x >= 0 && y >= 0 && x <= img.cols - 1 && y <= img.rows - 1)) return false;
    const int x0 = std::min(static_cast<int>(x), std::max(0, img.cols - 2));
    const int y0 = std::min(static_cast<int>(y), std::max(0, img.rows - 2));
    const int x1 = std::min(x0 + 1, img.cols - 1), y1 = std::min(y0 + 1, img.rows - 1);
    const double fx = x - x0, fy = y - y0;
    const float* r0 = img.ptr<float>(y0);
    const float* r1 = img.ptr<float>(y1);
    value = (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x1]);
    return true;
}

// ---------------------------------------------------------------------------------------------
// Geometry

struct Circle {
    Eigen::Vector2d c{0, 0};
    double r = 0;
};

struct Ellipse {
    Eigen::Vector2d c{0, 0};
    double a = 0, b = 0, angle = 0;
    double ca = 1, sa = 0;  // cos and sin of angle, for the distance functions
};

double circleDistance(const Circle& k, const Eigen::Vector2d& p) { return (p - k.c).norm() - k.r; }

// Signed distance to an ellipse (negative inside): Newton on the parameter of the closest point,
// started from the point's own polar angle; converges in a few steps for the mild eccentricities
// of sphere outlines.
double ellipseDistance(const Ellipse& e, const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - e.c;
    const double ca = e.ca, sa = e.sa;
    const double x = std::abs(ca * d.x() + sa * d.y()), y = std::abs(-sa * d.x() + ca * d.y());
    const double a = e.a, b = e.b;
    double t = std::atan2(a * y, b * x);
    for (int it = 0; it < 8; ++it) {
        const double ct = std::cos(t), st = std::sin(t);
        const double f = (a * a - b * b) * st * ct - x * a * st + y * b * ct;
        const double fp = (a * a - b * b) * (ct * ct - st * st) - x * a * ct - y * b * st;
        if (fp == 0) break;
        const double next = std::clamp(t - f / fp, 0.0, kPi / 2);
        if (std::abs(next - t) < 1e-12) {
            t = next;
            break;
        }
        t = next;
    }
    const double dist = std::hypot(x - a * std::cos(t), y - b * std::sin(t));
    const double level = (x / a) * (x / a) + (y / b) * (y / b);
    return level < 1 ? -dist : dist;
}

// Radius of the outline along the direction `theta` from its centre.
double radiusAlong(const SphereOutline& o, double theta) {
    if (!o.isEllipse) return o.radius;
    const double phi = theta - o.angle;
    const double bc = o.b * std::cos(phi), as = o.a * std::sin(phi);
    return o.a * o.b / std::sqrt(bc * bc + as * as);
}

// Points shifted and scaled to zero mean and unit RMS radius, so that the algebraic fits are well
// conditioned for coordinates in the thousands.
struct Normalisation {
    Eigen::Vector2d mean{0, 0};
    double scale = 1;
};

Normalisation normalisation(const std::vector<Eigen::Vector2d>& pts) {
    Normalisation n;
    for (const auto& p : pts) n.mean += p;
    n.mean /= static_cast<double>(pts.size());
    double s2 = 0;
    for (const auto& p : pts) s2 += (p - n.mean).squaredNorm();
    n.scale = std::sqrt(s2 / static_cast<double>(pts.size()));
    if (!(n.scale > 0)) n.scale = 1;
    return n;
}

// Algebraic (Kåsa) circle: x² + y² + Dx + Ey + F = 0 in least squares; exact for 3 points.
std::optional<Circle> kasaCircle(const std::vector<Eigen::Vector2d>& pts) {
    if (pts.size() < 3) return std::nullopt;
    const Normalisation n = normalisation(pts);
    Eigen::MatrixXd A(pts.size(), 3);
    Eigen::VectorXd rhs(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const Eigen::Vector2d q = (pts[i] - n.mean) / n.scale;
        A.row(static_cast<Eigen::Index>(i)) << q.x(), q.y(), 1.0;
        rhs(static_cast<Eigen::Index>(i)) = -q.squaredNorm();
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const auto& sv = svd.singularValues();
    if (!(sv(2) > 1e-9 * sv(0))) return std::nullopt;  // collinear
    const Eigen::Vector3d s = svd.solve(rhs);
    const Eigen::Vector2d c(-s(0) / 2, -s(1) / 2);
    const double r2 = c.squaredNorm() - s(2);
    if (!(r2 > 0) || r2 > 1e12) return std::nullopt;
    return Circle{n.mean + n.scale * c, n.scale * std::sqrt(r2)};
}

// Geometric circle fit (least squares of the point-to-circle distances) by Gauss-Newton from an
// algebraic start: the algebraic fit is biased towards smaller circles on partial arcs.
std::optional<Circle> geometricCircle(const std::vector<Eigen::Vector2d>& pts) {
    auto start = kasaCircle(pts);
    if (!start || pts.size() == 3) return start;
    Circle k = *start;
    for (int it = 0; it < 20; ++it) {
        Eigen::Matrix3d JtJ = Eigen::Matrix3d::Zero();
        Eigen::Vector3d Jtr = Eigen::Vector3d::Zero();
        for (const auto& p : pts) {
            const Eigen::Vector2d d = p - k.c;
            const double len = d.norm();
            if (len < 1e-12) continue;
            const Eigen::Vector3d j(-d.x() / len, -d.y() / len, -1.0);
            const double res = len - k.r;
            JtJ += j * j.transpose();
            Jtr += j * res;
        }
        const Eigen::Vector3d step = JtJ.ldlt().solve(-Jtr);
        if (!step.allFinite()) break;
        k.c += step.head<2>();
        k.r += step(2);
        if (step.norm() < 1e-10 * (1 + k.r)) break;
    }
    if (!(k.r > 0) || !k.c.allFinite()) return start;
    return k;
}

// Direct least-squares ellipse (Fitzgibbon's constraint 4AC − B² = 1, in Halíř and Flusser's
// numerically stable form), in double precision on normalised coordinates; exact for 5 points of
// an ellipse. nullopt when the points are degenerate or fit no ellipse.
std::optional<Ellipse> directEllipse(const std::vector<Eigen::Vector2d>& pts) {
    if (pts.size() < 5) return std::nullopt;
    const Normalisation n = normalisation(pts);
    const auto count = static_cast<Eigen::Index>(pts.size());
    Eigen::MatrixXd D1(count, 3), D2(count, 3);
    for (Eigen::Index i = 0; i < count; ++i) {
        const Eigen::Vector2d q = (pts[static_cast<std::size_t>(i)] - n.mean) / n.scale;
        D1.row(i) << q.x() * q.x(), q.x() * q.y(), q.y() * q.y();
        D2.row(i) << q.x(), q.y(), 1.0;
    }
    const Eigen::Matrix3d S1 = D1.transpose() * D1, S2 = D1.transpose() * D2, S3 = D2.transpose() * D2;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(S3);
    if (!lu.isInvertible()) return std::nullopt;
    const Eigen::Matrix3d T = -lu.solve(S2.transpose());
    const Eigen::Matrix3d M = S1 + S2 * T;
    Eigen::Matrix3d Mc;
    Mc.row(0) = M.row(2) / 2;
    Mc.row(1) = -M.row(1);
    Mc.row(2) = M.row(0) / 2;
    const Eigen::EigenSolver<Eigen::Matrix3d> es(Mc);
    if (es.info() != Eigen::Success) return std::nullopt;
    std::optional<Eigen::Vector3d> a1;
    double bestEigen = 0;
    for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d v = es.eigenvectors().col(i).real();
        if (4 * v(0) * v(2) - v(1) * v(1) <= 0) continue;
        // Several admissible vectors only arise from rounding; the smallest eigenvalue is the fit.
        const double ev = std::abs(es.eigenvalues()(i).real());
        if (!a1 || ev < bestEigen) {
            a1 = v;
            bestEigen = ev;
        }
    }
    if (!a1) return std::nullopt;
    const Eigen::Vector3d a2 = T * *a1;
    const double A = (*a1)(0), B = (*a1)(1), C = (*a1)(2), D = a2(0), E = a2(1), F = a2(2);
    // Centre: where the gradient of the conic vanishes.
    Eigen::Matrix2d Q;
    Q << A, B / 2, B / 2, C;
    const Eigen::Vector2d c = (2 * Q).ldlt().solve(Eigen::Vector2d(-D, -E));
    const double f0 = F + 0.5 * (D * c.x() + E * c.y());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> qs(Q);
    const Eigen::Vector2d lambda = qs.eigenvalues();  // ascending
    const double s0 = -f0 / lambda(0), s1 = -f0 / lambda(1);
    if (!(s0 > 0 && s1 > 0) || !c.allFinite()) return std::nullopt;
    // The conic's overall sign is arbitrary, so either eigenvector may belong to the long axis.
    const int major = s0 >= s1 ? 0 : 1;
    Ellipse e;
    e.c = n.mean + n.scale * c;
    e.a = n.scale * std::sqrt(std::max(s0, s1));
    e.b = n.scale * std::sqrt(std::min(s0, s1));
    const Eigen::Vector2d axis = qs.eigenvectors().col(major);
    e.angle = std::atan2(axis.y(), axis.x());
    if (e.angle > kPi / 2) e.angle -= kPi;
    if (e.angle <= -kPi / 2) e.angle += kPi;
    if (!(e.a > 0 && e.b > 0) || !std::isfinite(e.angle)) return std::nullopt;
    e.ca = std::cos(e.angle);
    e.sa = std::sin(e.angle);
    return e;
}

std::optional<Circle> circleThrough(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                                    const Eigen::Vector2d& r) {
    const double ax = q.x() - p.x(), ay = q.y() - p.y(), bx = r.x() - p.x(), by = r.y() - p.y();
    const double d = 2 * (ax * by - ay * bx);
    if (std::abs(d) < 1e-12) return std::nullopt;
    const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by;
    const Eigen::Vector2d c(p.x() + (by * a2 - ay * b2) / d, p.y() + (ax * b2 - bx * a2) / d);
    return Circle{c, (c - p).norm()};
}

double rms(const std::vector<double>& v) {
    if (v.empty()) return 0;
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s / static_cast<double>(v.size()));
}

// Outlier threshold from the spread of the current inliers: 3 sigma (MAD estimate), never above
// 2 px (a rim point that far off is another edge) and never so tight that rim aliasing alone
// (a few tenths of a pixel) throws good points away.
double inlierTolerance(const std::vector<double>& inlierResiduals) {
    std::vector<double> absRes;
    absRes.reserve(inlierResiduals.size());
    for (double r : inlierResiduals) absRes.push_back(std::abs(r));
    const double sigma = 1.4826 * median(std::move(absRes));
    return std::clamp(3 * sigma, 0.5, 2.0);
}

// A rim point farther than this from the fitted curve belongs to another edge (a reflection
// inside the ball, the stand).
constexpr double kRimTolerance = 2.0;

// First-order (Sampson) distance to an ellipse: cheap, for scoring RANSAC hypotheses.
double ellipseSampson(const Ellipse& e, const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - e.c;
    const double x = (e.ca * d.x() + e.sa * d.y()) / e.a, y = (-e.sa * d.x() + e.ca * d.y()) / e.b;
    const double n = 2 * std::sqrt(x * x / (e.a * e.a) + y * y / (e.b * e.b));
    return n > 0 ? (x * x + y * y - 1) / n : 1e9;
}

// What the outline of the sphere being refined may look like. Perspective makes it an ellipse
// elongated along the line from the principal point (taken as the image centre), by 1/cos of the
// off-axis angle; with a lens of at most 120° horizontal field of view that bounds the elongation
// at a given distance from the centre (barrel distortion only rounds the outline further). Without
// this, an ellipse happily bends onto reflections inside the ball where the rim has no contrast.
struct ShapePrior {
    Eigen::Vector2d center{0, 0};
    double radius = 0;
    Eigen::Vector2d imageCenter{0, 0};
    double minFocal = 1;
};

ShapePrior shapePrior(const SphereOutline& guess, cv::Size image) {
    ShapePrior p;
    p.center = guess.center;
    p.radius = guess.radius;
    p.imageCenter = Eigen::Vector2d(0.5 * (image.width - 1), 0.5 * (image.height - 1));
    p.minFocal = 0.5 * std::max(image.width, image.height) / std::tan(60.0 * kPi / 180);
    return p;
}

bool plausible(const ShapePrior& prior, const Circle& k) {
    return k.r >= 0.5 * prior.radius && k.r <= 1.5 * prior.radius &&
           (k.c - prior.center).norm() <= 0.35 * prior.radius;
}

bool plausible(const ShapePrior& prior, const Ellipse& e) {
    if (!(e.b >= 0.5 * prior.radius && e.a <= 1.5 * prior.radius)) return false;
    if (!((e.c - prior.center).norm() <= 0.35 * prior.radius)) return false;
    const Eigen::Vector2d off = e.c - prior.imageCenter;
    const double d = off.norm();
    const double maxElongation = std::sqrt(1 + (d / prior.minFocal) * (d / prior.minFocal));
    if (e.a > 1.01 * maxElongation * e.b + 0.5) return false;
    if (e.a - e.b > 1.0 && d > 0.05 * prior.minFocal) {
        const double cosToRadial = std::abs(e.ca * off.x() + e.sa * off.y()) / d;
        if (cosToRadial < std::cos(25.0 * kPi / 180)) return false;
    }
    return true;
}

struct RobustFit {
    bool isEllipse = false;
    Circle circle;
    Ellipse ellipse;
    std::vector<char> inliers;
    int count = 0;
    double residual = 0;  // RMS over the inliers
};

SphereOutline toOutline(const RobustFit& f) {
    SphereOutline o;
    if (f.isEllipse) {
        o.center = f.ellipse.c;
        o.a = f.ellipse.a;
        o.b = f.ellipse.b;
        o.angle = f.ellipse.angle;
        o.radius = 0.5 * (o.a + o.b);
        o.isEllipse = true;
    } else {
        o = SphereOutline::circle(f.circle.c, f.circle.r);
    }
    o.rimResidual = f.residual;
    o.rimPoints = f.count;
    return o;
}

// ---------------------------------------------------------------------------------------------
// Rim search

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

struct RimSearch {
    std::optional<RobustFit> fit;
    int rays = 0;  // rays that could be searched (inside the photo)
};

// The photo around an outline, converted and boosted for the rim search: only this neighbourhood
// is processed at full resolution (photos can be 24 MP).
struct RimCrop {
    cv::Rect roi;
    // The brightest channel, boosted to find the rim's edges and linear to place them.
    cv::Mat boosted, linear;
    double noiseFloor = 0;
    bool ok = false;
};

// The pixels a rim search around `guess` with a radial window of ±`window` reads.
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

// One round of rim search around `guess` with a radial window of ±`window` pixels.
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
