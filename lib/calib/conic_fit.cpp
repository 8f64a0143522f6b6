#include "calib/conic_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

#include "calib/outline_pixels.h"

namespace relume::calib::detail {

namespace {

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

}  // namespace

double circleDistance(const Circle& k, const Eigen::Vector2d& p) { return (p - k.c).norm() - k.r; }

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

double radiusAlong(const SphereOutline& o, double theta) {
    if (!o.isEllipse) return o.radius;
    const double phi = theta - o.angle;
    const double bc = o.b * std::cos(phi), as = o.a * std::sin(phi);
    return o.a * o.b / std::sqrt(bc * bc + as * as);
}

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

double inlierTolerance(const std::vector<double>& inlierResiduals) {
    std::vector<double> absRes;
    absRes.reserve(inlierResiduals.size());
    for (double r : inlierResiduals) absRes.push_back(std::abs(r));
    const double sigma = 1.4826 * median(std::move(absRes));
    return std::clamp(3 * sigma, 0.5, 2.0);
}

double ellipseSampson(const Ellipse& e, const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = p - e.c;
    const double x = (e.ca * d.x() + e.sa * d.y()) / e.a, y = (-e.sa * d.x() + e.ca * d.y()) / e.b;
    const double n = 2 * std::sqrt(x * x / (e.a * e.a) + y * y / (e.b * e.b));
    return n > 0 ? (x * x + y * y - 1) / n : 1e9;
}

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

}  // namespace relume::calib::detail
