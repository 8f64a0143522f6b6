#pragma once
// Circle and ellipse fitting for the sphere outline (algebraic, geometric, direct and through
// three points), distances to them, the shape a sphere's outline may take, and the robust fit's
// result. Internal to calib (the API is calib/sphere_outline.h).
#include <Eigen/Core>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "calib/sphere_outline.h"

namespace relume::calib::detail {

inline constexpr double kPi = std::numbers::pi;

struct Circle {
    Eigen::Vector2d c{0, 0};
    double r = 0;
};

struct Ellipse {
    Eigen::Vector2d c{0, 0};
    double a = 0, b = 0, angle = 0;
    double ca = 1, sa = 0;  // cos and sin of angle, for the distance functions
};

double circleDistance(const Circle& k, const Eigen::Vector2d& p);

// Signed distance to an ellipse (negative inside): Newton on the parameter of the closest point,
// started from the point's own polar angle; converges in a few steps for the mild eccentricities
// of sphere outlines.
double ellipseDistance(const Ellipse& e, const Eigen::Vector2d& p);

// Radius of the outline along the direction `theta` from its centre.
double radiusAlong(const SphereOutline& o, double theta);

// Algebraic (Kåsa) circle: x² + y² + Dx + Ey + F = 0 in least squares; exact for 3 points.
std::optional<Circle> kasaCircle(const std::vector<Eigen::Vector2d>& pts);

// Geometric circle fit (least squares of the point-to-circle distances) by Gauss-Newton from an
// algebraic start: the algebraic fit is biased towards smaller circles on partial arcs.
std::optional<Circle> geometricCircle(const std::vector<Eigen::Vector2d>& pts);

// Direct least-squares ellipse (Fitzgibbon's constraint 4AC − B² = 1, in Halíř and Flusser's
// numerically stable form), in double precision on normalised coordinates; exact for 5 points of
// an ellipse. nullopt when the points are degenerate or fit no ellipse.
std::optional<Ellipse> directEllipse(const std::vector<Eigen::Vector2d>& pts);

std::optional<Circle> circleThrough(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                                    const Eigen::Vector2d& r);

double rms(const std::vector<double>& v);

// Outlier threshold from the spread of the current inliers: 3 sigma (MAD estimate), never above
// 2 px (a rim point that far off is another edge) and never so tight that rim aliasing alone
// (a few tenths of a pixel) throws good points away.
double inlierTolerance(const std::vector<double>& inlierResiduals);

// First-order (Sampson) distance to an ellipse: cheap, for scoring RANSAC hypotheses.
double ellipseSampson(const Ellipse& e, const Eigen::Vector2d& p);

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

ShapePrior shapePrior(const SphereOutline& guess, cv::Size image);

bool plausible(const ShapePrior& prior, const Circle& k);
bool plausible(const ShapePrior& prior, const Ellipse& e);

struct RobustFit {
    bool isEllipse = false;
    Circle circle;
    Ellipse ellipse;
    std::vector<char> inliers;
    int count = 0;
    double residual = 0;  // RMS over the inliers
};

SphereOutline toOutline(const RobustFit& f);

}  // namespace relume::calib::detail
