#include "calib/chart_detection.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/mcc.hpp>

#include "model/color.h"

namespace relume::calib {
namespace {

using Corners = std::array<Eigen::Vector2d, 4>;

// The chart box in chart coordinates, in printed order (mcc's box model).
const Corners kBox = {Eigen::Vector2d(0, 0), Eigen::Vector2d(kChartWidth, 0),
                      Eigen::Vector2d(kChartWidth, kChartHeight), Eigen::Vector2d(0, kChartHeight)};

// The outer corners of the corner patches, what a user clicks.
const Corners kPatchArea = {Eigen::Vector2d(0.25, 0.25), Eigen::Vector2d(kChartWidth - 0.25, 0.25),
                            Eigen::Vector2d(kChartWidth - 0.25, kChartHeight - 0.25),
                            Eigen::Vector2d(0.25, kChartHeight - 0.25)};

std::vector<cv::Point2f> toCv(const Corners& c) {
    std::vector<cv::Point2f> out;
    for (const auto& p : c) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    return out;
}

Eigen::Vector2d apply(const cv::Matx33d& h, const Eigen::Vector2d& p) {
    const cv::Vec3d q = h * cv::Vec3d(p.x(), p.y(), 1.0);
    return {q[0] / q[2], q[1] / q[2]};
}

// The four symmetries of a 4 × 6 grid, as maps of chart coordinates: where, on the printed chart,
// the point seen at chart coordinates p really is.
enum class Symmetry { Identity, Rotate180, MirrorLeftRight, MirrorTopBottom };
constexpr std::array<Symmetry, 4> kSymmetries = {Symmetry::Identity, Symmetry::Rotate180,
                                                 Symmetry::MirrorLeftRight, Symmetry::MirrorTopBottom};

const char* symmetryName(Symmetry s) {
    switch (s) {
        case Symmetry::Identity: return "as printed";
        case Symmetry::Rotate180: return "rotated 180°";
        case Symmetry::MirrorLeftRight: return "mirrored left-right";
        case Symmetry::MirrorTopBottom: return "mirrored top-bottom";
    }
    return "?";
}

// Whether the symmetry reverses the rows (x) and the columns (y) of the chart.
bool flipsX(Symmetry s) { return s == Symmetry::Rotate180 || s == Symmetry::MirrorLeftRight; }
bool flipsY(Symmetry s) { return s == Symmetry::Rotate180 || s == Symmetry::MirrorTopBottom; }

// Chart-coordinate map of the symmetry (an involution, so it is its own inverse).
cv::Matx33d symmetryMatrix(Symmetry s) {
    const bool flipX = flipsX(s), flipY = flipsY(s);
    return cv::Matx33d(flipX ? -1 : 1, 0, flipX ? kChartWidth : 0, 0, flipY ? -1 : 1, flipY ? kChartHeight : 0,
                       0, 0, 1);
}

// Trimmed mean (middle 80 %) of one channel.
double trimmedMean(std::vector<float>& values) {
    std::sort(values.begin(), values.end());
    const std::size_t cut = values.size() / 10;
    double sum = 0;
    for (std::size_t i = cut; i < values.size() - cut; ++i) sum += values[i];
    return sum / static_cast<double>(values.size() - 2 * cut);
}

// Measures the patch centred at chart coordinates `center` under homography h (chart → photo).
PatchMeasurement measurePatch(const cv::Mat& photo, const cv::Matx33d& h, const Eigen::Vector2d& center,
                              const ChartOptions& options) {
    PatchMeasurement m;
    m.center = apply(h, center);
    const double half = 0.5 * options.sampleShare * kPatchSide;
    const Corners square = {center + Eigen::Vector2d(-half, -half), center + Eigen::Vector2d(half, -half),
                            center + Eigen::Vector2d(half, half), center + Eigen::Vector2d(-half, half)};
    std::vector<cv::Point> polygon;
    for (int k = 0; k < 4; ++k) {
        m.region[k] = apply(h, square[k]);
        polygon.emplace_back(static_cast<int>(std::lround(m.region[k].x())), static_cast<int>(std::lround(m.region[k].y())));
    }
    const cv::Rect bounds = cv::boundingRect(polygon);
    if ((bounds & cv::Rect(0, 0, photo.cols, photo.rows)) != bounds) {
        m.problem = "outside the photo";
        return m;
    }
    cv::Mat mask(bounds.size(), CV_8U, cv::Scalar(0));
    for (auto& p : polygon) p -= bounds.tl();
    cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
    std::array<std::vector<float>, 3> channels;
    int bright = 0, dark = 0;
    const float sat = static_cast<float>(options.saturation);
    for (int y = 0; y < bounds.height; ++y) {
        const auto* px = photo.ptr<cv::Vec3f>(bounds.y + y) + bounds.x;
        const auto* mk = mask.ptr<std::uint8_t>(y);
        for (int x = 0; x < bounds.width; ++x) {
            if (!mk[x]) continue;
            const cv::Vec3f& c = px[x];
            bright += c[0] >= sat || c[1] >= sat || c[2] >= sat;
            dark += c[0] <= 0.0f || c[1] <= 0.0f || c[2] <= 0.0f;
            for (int ch = 0; ch < 3; ++ch) channels[ch].push_back(c[ch]);
        }
    }
    m.pixels = static_cast<int>(channels[0].size());
    if (m.pixels < 9) {
        m.problem = "too small in the photo (" + std::to_string(m.pixels) + " pixels)";
        return m;
    }
    for (int ch = 0; ch < 3; ++ch) m.linear[ch] = trimmedMean(channels[ch]);
    // A few clipped pixels are noise or dust; more than 2 % means the mean is biased.
    if (bright > m.pixels / 50) m.problem = "clipped (bright)";
    else if (dark > m.pixels / 10) m.problem = "clipped (dark)";
    m.usable = m.problem.empty();
    return m;
}

// How badly a per-channel gain and offset map the measured patches onto the reference in this
// order: residual variance over reference variance, summed over channels.
double orderResidual(const std::array<PatchMeasurement, kChartPatches>& measured, const ChartReference& reference) {
    double total = 0;
    for (int ch = 0; ch < 3; ++ch) {
        Eigen::MatrixXd a(kChartPatches, 2);
        Eigen::VectorXd b(kChartPatches);
        int n = 0;
        for (int i = 0; i < kChartPatches; ++i) {
            if (!measured[i].usable) continue;
            a.row(n) << measured[i].linear[ch], 1.0;
            b[n] = reference.linear[i][ch];
            ++n;
        }
        a.conservativeResize(n, 2);
        b.conservativeResize(n);
        const Eigen::Vector2d x = a.colPivHouseholderQr().solve(b);
        const double variance = (b.array() - b.mean()).square().sum();
        total += (a * x - b).squaredNorm() / std::max(variance, 1e-12);
    }
    return total;
}

std::array<PatchMeasurement, kChartPatches> measureAll(const cv::Mat& photo, const cv::Matx33d& h,
                                                       const ChartOptions& options) {
    std::array<PatchMeasurement, kChartPatches> out;
    for (int i = 0; i < kChartPatches; ++i) out[i] = measurePatch(photo, h, patchCenterOnChart(i), options);
    return out;
}

cv::Matx33d homography(const Corners& from, const Corners& to) {
    return cv::Matx33d(cv::getPerspectiveTransform(toCv(from), toCv(to)));  // CV_64F
}

// Given chart → photo under an unknown symmetry, finds the symmetry and measures in printed order.
Expected<ChartMeasurement> resolveOrientation(const cv::Mat& photo, const cv::Matx33d& seen,
                                              const ChartReference& reference, const ChartOptions& options,
                                              std::string method) {
    struct Candidate {
        Symmetry symmetry;
        cv::Matx33d h;
        std::array<PatchMeasurement, kChartPatches> patches;
        double residual;
    };
    // The patches are measured once, where the detector or the user put the grid; each order is
    // then a permutation of them (the symmetries map the grid of centres onto itself).
    const auto seenPatches = measureAll(photo, seen, options);
    const int usable = static_cast<int>(std::count_if(seenPatches.begin(), seenPatches.end(), [](const auto& p) { return p.usable; }));
    if (usable < 12) {
        std::string which;
        for (int i = 0; i < kChartPatches; ++i)
            if (!seenPatches[i].usable) which += (which.empty() ? "" : ", ") + std::to_string(i + 1) + " " + seenPatches[i].problem;
        return fail("only " + std::to_string(usable) + " of 24 patches can be measured (" + which +
                    "); the chart must be whole, in focus and neither over- nor underexposed in the photo");
    }
    std::vector<Candidate> candidates;
    for (Symmetry s : kSymmetries) {
        // Printed coordinates p are seen at symmetry(p): chart → photo is seen · S, and printed
        // patch (row, column) lies at the seen grid position the symmetry sends it to.
        const bool flipX = flipsX(s), flipY = flipsY(s);
        std::array<PatchMeasurement, kChartPatches> patches;
        for (int i = 0; i < kChartPatches; ++i) {
            const int row = i / kChartColumns, column = i % kChartColumns;
            patches[i] = seenPatches[(flipY ? kChartRows - 1 - row : row) * kChartColumns +
                                     (flipX ? kChartColumns - 1 - column : column)];
        }
        candidates.push_back({s, seen * symmetryMatrix(s), std::move(patches), 0.0});
        candidates.back().residual = orderResidual(candidates.back().patches, reference);
    }
    std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) { return a.residual < b.residual; });
    const double margin = candidates[1].residual / std::max(candidates[0].residual, 1e-12);
    if (margin < options.minOrientationMargin)
        return fail("the patch order is unclear: read " + std::string(symmetryName(candidates[0].symmetry)) +
                    ", the chart fits its reference only " + std::to_string(margin).substr(0, 4) + "× better than read " +
                    symmetryName(candidates[1].symmetry) +
                    "; is it a ColorChecker Classic (24 patches), whole and evenly lit?");
    ChartMeasurement m;
    m.method = std::move(method);
    m.orientationMargin = margin;
    m.patches = std::move(candidates[0].patches);
    for (int k = 0; k < 4; ++k) m.corners[k] = apply(candidates[0].h, kBox[k]);
    const Eigen::Vector2d top = m.corners[1] - m.corners[0], left = m.corners[3] - m.corners[0];
    // As printed, going along the top edge then down the left edge turns clockwise on screen.
    m.mirrored = top.x() * left.y() - top.y() * left.x() < 0;
    // The rotation of the chart after undoing a left-right mirror; photo y runs down.
    m.rotationDeg = std::atan2(-top.y(), m.mirrored ? -top.x() : top.x()) * 180.0 / std::numbers::pi;
    return m;
}

// The user's corners in order, with the first side along the chart's rows (the long side).
Expected<Corners> orderUserCorners(const Corners& c) {
    auto side = [&](int a, int b) { return (c[a] - c[b]).norm(); };
    const double first = side(0, 1) + side(2, 3), second = side(1, 2) + side(3, 0);
    if (std::min(first, second) < 4.0)
        return fail("the four chart corners are (nearly) the same point; give the outer corners of the four corner patches");
    // Convex and simple: the cross products around the quad share one sign.
    int positive = 0, negative = 0;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d e1 = c[(k + 1) % 4] - c[k], e2 = c[(k + 2) % 4] - c[(k + 1) % 4];
        const double cross = e1.x() * e2.y() - e1.y() * e2.x();
        positive += cross > 0;
        negative += cross < 0;
    }
    if (positive != 4 && negative != 4)
        return fail("the four chart corners do not go around the chart in order; give them clockwise or counter-clockwise");
    if (first >= second) return c;
    return Corners{c[1], c[2], c[3], c[0]};
}

}  // namespace

std::string ChartMeasurement::orientation() const {
    const int quarter = static_cast<int>(std::lround(rotationDeg / 90.0));
    std::string text;
    switch (((quarter % 4) + 4) % 4) {
        case 0: text = "upright"; break;
        case 1: text = "rotated 90° counter-clockwise"; break;
        case 2: text = "rotated 180°"; break;
        default: text = "rotated 90° clockwise"; break;
    }
    return mirrored ? text + ", mirrored left-right" : text;
}

int ChartMeasurement::usableCount() const {
    return static_cast<int>(std::count_if(patches.begin(), patches.end(), [](const auto& p) { return p.usable; }));
}

Expected<ChartMeasurement> measureChart(const cv::Mat& photo, const ChartReference& reference,
                                        const ChartOptions& options, const std::optional<Corners>& corners) {
    if (photo.empty() || photo.type() != CV_32FC3) return fail("measureChart needs a linear RGB float image");
    if (corners) {
        auto ordered = orderUserCorners(*corners);
        if (!ordered) return std::unexpected(ordered.error());
        for (const auto& p : *ordered)
            if (p.x() < 0 || p.y() < 0 || p.x() > photo.cols || p.y() > photo.rows)
                return fail("a chart corner (" + std::to_string(static_cast<int>(p.x())) + ", " +
                            std::to_string(static_cast<int>(p.y())) + ") is outside the photo (" +
                            std::to_string(photo.cols) + " × " + std::to_string(photo.rows) + ")");
        return resolveOrientation(photo, homography(kPatchArea, *ordered), reference, options, "corners");
    }
    // mcc works on 8-bit BGR, as a camera's JPEG would be.
    cv::Mat srgb8(photo.size(), CV_8UC3);
    for (int y = 0; y < photo.rows; ++y) {
        const auto* in = photo.ptr<cv::Vec3f>(y);
        auto* out = srgb8.ptr<cv::Vec3b>(y);
        for (int x = 0; x < photo.cols; ++x)
            for (int ch = 0; ch < 3; ++ch)
                out[x][2 - ch] = static_cast<std::uint8_t>(std::lround(255.0f * model::linearToSrgb(in[x][ch])));
    }
    auto detector = cv::mcc::CCheckerDetector::create();
    if (!detector->process(srgb8, cv::mcc::MCC24, 1))
        return fail(ErrorCode::ChartNotFound,
                    "no ColorChecker Classic found in the photo; check that all 24 patches are visible, or give "
                    "the outer corners of its four corner patches by hand");
    const auto checker = detector->getBestColorChecker();
    const auto box = checker->getBox();
    if (box.size() != 4) return fail("the chart detector returned an unexpected outline");
    Corners seen;
    for (int k = 0; k < 4; ++k) seen[k] = Eigen::Vector2d(box[k].x, box[k].y);
    return resolveOrientation(photo, homography(kBox, seen), reference, options, "mcc");
}

}  // namespace relume::calib
