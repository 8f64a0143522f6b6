#include "align/mi_refine.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "align/mutual_information.h"
#include "align/reprojection.h"

namespace relume::align {

namespace {

constexpr int kParams = 7;

// Renders are supersampled only at coarse scales, where triangles are smaller than pixels.
int supersampleFor(const MiRefineOptions& options, const model::Camera& c) {
    return std::max(c.width, c.height) < options.supersampleBelow ? options.supersample : 1;
}

double halfDiagonal(const model::Camera& c) { return 0.5 * std::hypot(c.width, c.height); }

// What the photo is compared with: geometric renders of the mesh, or the mesh textured by the
// aligned photos when there are any (never supersampled: their pyramid gives the coarsest level
// at least as sharp as the render, which is the anti-aliasing a texture needs).
struct Renders {
    const model::Mesh& mesh;
    const VertexOcclusion& occlusion;
    const PhotoTexture* aligned;
    GeometricKind kind;
    const raster::IdRaster& raster;

    GeometricImage operator()(const model::Camera& c, int supersample, int threads) const {
        if (aligned) return aligned->render(mesh, c, threads, raster);
        return renderGeometricSupersampled(mesh, occlusion, c, kind, supersample, threads, raster);
    }
};

class NegativeMi : public cv::MinProblemSolver::Function {
public:
    NegativeMi(const Renders& renders, const model::Camera& base, MutualInformation& mi,
               const MiRefineOptions& options, const SceneDepth& depth, bool refineFocal, const Job& job)
        : m_renders(renders), m_base(base), m_mi(mi), m_supersample(supersampleFor(options, base)), m_depth(depth),
          m_refineFocal(refineFocal), m_job(job) {}

    int getDims() const override { return kParams; }
    double calc(const double* x) const override {
        m_job.checkCancelled();
        double p[kParams];
        std::copy(x, x + kParams, p);
        if (!m_refineFocal) p[6] = 0;
        const model::Camera c = perturbedCamera(m_base, p, m_base.fx, halfDiagonal(m_base), m_depth);
        ++m_evaluations;
        return -m_mi(m_renders(c, m_supersample, m_job.threads()));
    }
    int evaluations() const { return m_evaluations; }

private:
    const Renders& m_renders;
    model::Camera m_base;
    MutualInformation& m_mi;
    int m_supersample;
    SceneDepth m_depth;
    bool m_refineFocal;
    const Job& m_job;
    mutable int m_evaluations = 0;
};

}  // namespace

const char* miRegionName(MiRegion r) {
    switch (r) {
        case MiRegion::Frame: return "frame";
        case MiRegion::Overlap: return "overlap";
        case MiRegion::Footprint: return "footprint";
    }
    return "?";
}

std::optional<MiRegion> parseMiRegion(std::string_view s) {
    for (auto r : {MiRegion::Frame, MiRegion::Overlap, MiRegion::Footprint})
        if (s == miRegionName(r)) return r;
    return std::nullopt;
}

MiRefineOptions miOptionsAgainstPhotos() {
    MiRefineOptions o;
    o.levels = {256, 512};
    o.restarts = 1;
    o.finestRestarts = 1;
    o.region = MiRegion::Overlap;
    return o;
}

SceneDepth sceneDepth(const model::Mesh& mesh, const model::Camera& c) {
    std::vector<double> z;
    for (const auto& p : mesh.positions) {
        const Eigen::Vector3d q = c.toCamera(p.cast<double>());
        if (q.z() <= 0) continue;
        const double u = c.fx * q.x() / q.z() + c.cx, v = c.fy * q.y() / q.z() + c.cy;
        if (u >= -0.5 && v >= -0.5 && u <= c.width - 0.5 && v <= c.height - 0.5) z.push_back(q.z());
    }
    SceneDepth d;
    if (z.empty()) return d;
    std::sort(z.begin(), z.end());
    d.median = z[z.size() / 2];
    // Half the central 68 % range: a robust standard deviation.
    const double lo = z[static_cast<std::size_t>(0.16 * static_cast<double>(z.size() - 1))];
    const double hi = z[static_cast<std::size_t>(0.84 * static_cast<double>(z.size() - 1))];
    d.spread = std::max(0.5 * (hi - lo), 0.05 * d.median);
    return d;
}

model::Camera perturbedCamera(const model::Camera& base, const double* x, double fLevel, double rLevel,
                              const SceneDepth& depth) {
    const double d = depth.median, sigma = depth.spread;
    // Orbit and dolly: a point at depth d ± σ moves by f·s·σ/d² for a sideways shift s, and at the
    // image edge by r·δ·σ/d² for a shift δ along the axis; one unit is one pixel of that motion.
    const double sideways = d * d / (fLevel * sigma), along = d * d / (rLevel * sigma);
    const Eigen::Vector3d shift(x[3] * sideways, x[4] * sideways, x[5] * along);
    // The orbit keeps the axis on the point (0, 0, d) of the old camera frame.
    const Eigen::Vector3d axis = Eigen::Vector3d(-shift.x(), -shift.y(), d).normalized();
    const Eigen::Matrix3d look = Eigen::Quaterniond::FromTwoVectors(axis, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d omega(x[0] / fLevel, x[1] / fLevel, x[2] / rLevel);
    const double angle = omega.norm();
    const Eigen::Matrix3d turn =
        angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    model::Camera c = base;
    const Eigen::Vector3d centre = base.center() + base.R.transpose() * shift;
    c.R = turn * look * base.R;
    c.t = -c.R * centre;
    // Dolly: the focal follows the distance to depth d; zoom: a factor on top.
    const double focal = (d - shift.z()) / d * std::exp(x[6] / rLevel);
    c.fx *= focal;
    c.fy *= focal;
    return c;
}

Expected<MiRefineResult> refineByMutualInformation(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                                                   const cv::Mat& photoGray, const model::Camera& start,
                                                   const MiRefineOptions& options, const Job& job,
                                                   const PhotoTexture* aligned, const raster::IdRaster& raster) {
    const auto t0 = std::chrono::steady_clock::now();
    if (photoGray.type() != CV_8U || photoGray.cols != start.width || photoGray.rows != start.height)
        return fail("the photo is " + std::to_string(photoGray.cols) + "×" + std::to_string(photoGray.rows) +
                    " but the camera is for " + std::to_string(start.width) + "×" + std::to_string(start.height) +
                    " images");
    if (options.levels.empty()) return fail("no image scale to refine at");
    const bool againstPhotos = aligned && !aligned->empty();
    if (!againstPhotos && occlusion.front.size() != mesh.positions.size())
        return fail("the occlusion does not belong to this mesh");

    const cv::Mat photo = undistortedPhoto(photoGray, start);
    model::Camera current = start;
    current.dist = {0, 0, 0, 0, 0};
    const SceneDepth depth = sceneDepth(mesh, current);
    if (depth.median <= 0)
        return fail(ErrorCode::NoStartCamera,
                    "the mesh does not appear in the photo from this camera (no vertex projects into the "
                    "image); give a start camera that sees the object (a camera, or picked point pairs)");

    const Renders renders{mesh, occlusion, againstPhotos ? aligned : nullptr, options.kind, raster};
    MiRefineResult result;
    const int longest = std::max(start.width, start.height);
    std::vector<cv::Mat> pyramid;
    for (std::size_t li = 0; li < options.levels.size(); ++li) {
        const double s = std::min(1.0, static_cast<double>(options.levels[li]) / longest);
        const int w = std::max(8, static_cast<int>(std::lround(start.width * s)));
        const int h = std::max(8, static_cast<int>(std::lround(start.height * s)));
        cv::Mat level;
        cv::resize(photo, level, cv::Size(w, h), 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        pyramid.push_back(level);
    }

    // MI of the start camera at the finest scale, and the coverage check at the coarsest.
    const cv::Mat& finest = pyramid.back();
    MutualInformation finestMi(finest, options.bins, options.region != MiRegion::Overlap);
    const model::Camera startFinest = current.resampled(finest.cols, finest.rows);
    const GeometricImage startRender = renders(startFinest, supersampleFor(options, startFinest), job.threads());
    if (startRender.coverage < options.minCoverage) {
        std::ostringstream m;
        m << "the mesh covers only " << startRender.coverage * 100 << " % of the photo from this camera (at least "
          << options.minCoverage * 100 << " % needed); give a start camera that sees the object";
        return fail(m.str());
    }
    // The footprint region of a scale: where the start camera sees the mesh, grown by the margin.
    auto footprint = [&](const GeometricImage& render, double levelScale) {
        cv::Mat region = render.covered * 255;
        const int margin = std::max(1, static_cast<int>(std::lround(options.footprintMarginPx * levelScale)));
        cv::dilate(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * margin + 1, 2 * margin + 1}));
        return region;
    };
    if (options.region == MiRegion::Footprint) finestMi.setRegion(footprint(startRender, 1.0));
    result.miBefore = finestMi(startRender);

    double step = options.initialStepPx;
    for (std::size_t li = 0; li < pyramid.size(); ++li) {
        const cv::Mat& level = pyramid[li];
        MutualInformation mi(level, options.bins, options.region != MiRegion::Overlap);
        MiLevelReport report;
        report.width = level.cols;
        report.height = level.rows;
        model::Camera levelCamera = current.resampled(level.cols, level.rows);
        const GeometricImage levelStart =
            renders(levelCamera, supersampleFor(options, levelCamera), job.threads());
        if (options.region == MiRegion::Footprint)
            mi.setRegion(footprint(levelStart, 1.0));
        report.miStart = mi(levelStart);
        double best = report.miStart;
        if (li == 0 && options.gridRangePx > 0 && options.gridStepPx > 0) {
            job.report(0, "aligning: searching pan and tilt");
            // Point-sampled renders are good enough to pick the basin, at a quarter of the cost.
            MiRefineOptions coarse = options;
            coarse.supersample = 1;
            NegativeMi f(renders, levelCamera, mi, coarse, depth, false, job);
            double bestX[kParams] = {0, 0, 0, 0, 0, 0, 0};
            double gridBest = -f.calc(bestX);
            const int steps = static_cast<int>(std::floor(options.gridRangePx / options.gridStepPx));
            for (int i = -steps; i <= steps; ++i)
                for (int k = -steps; k <= steps; ++k) {
                    const double x[kParams] = {i * options.gridStepPx, k * options.gridStepPx, 0, 0, 0, 0, 0};
                    const double value = -f.calc(x);
                    if (value > gridBest) {
                        gridBest = value;
                        std::copy(x, x + kParams, bestX);
                    }
                }
            report.evaluations += f.evaluations();
            levelCamera = perturbedCamera(levelCamera, bestX, levelCamera.fx, halfDiagonal(levelCamera), depth);
            best = mi(renders(levelCamera, supersampleFor(options, levelCamera), job.threads()));
        }
        double runStep = step;
        const bool finestLevel = li + 1 == pyramid.size();
        const int runs = finestLevel ? options.finestRestarts : options.restarts;
        for (int run = 0; run < runs; ++run) {
            job.report((li + (run + 0.5) / runs) / pyramid.size(),
                       "aligning at " + std::to_string(level.cols) + "×" + std::to_string(level.rows));
            cv::Ptr<NegativeMi> f(new NegativeMi(renders, levelCamera, mi, options, depth, options.refineFocal, job));
            cv::Mat initStep(1, kParams, CV_64F, cv::Scalar(runStep));
            if (!options.refineFocal) initStep.at<double>(0, 6) = 0;
            auto solver = cv::DownhillSolver::create(
                f, initStep, cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, options.maxEvaluations,
                                 options.tolerance));
            cv::Mat x(1, kParams, CV_64F, cv::Scalar(0));
            const double value = -solver->minimize(x);
            report.evaluations += f->evaluations();
            ++report.runs;
            if (value > best) {
                best = value;
                if (!options.refineFocal) x.at<double>(0, 6) = 0;
                levelCamera = perturbedCamera(levelCamera, x.ptr<double>(), levelCamera.fx, halfDiagonal(levelCamera), depth);
            }
            runStep *= 0.5;
        }
        report.miEnd = best;
        // Back to full resolution: the pose is shared, the focal scales with the image.
        const double focalFactor = levelCamera.fx / current.resampled(level.cols, level.rows).fx;
        current.R = levelCamera.R;
        current.t = levelCamera.t;
        current.fx *= focalFactor;
        current.fy *= focalFactor;
        result.evaluations += report.evaluations;
        result.levels.push_back(report);
        // The next scale has twice the pixels: what was sub-pixel here is about a pixel there.
        step = std::max(2.0, options.initialStepPx * 0.5);
    }

    const model::Camera finalFinest = current.resampled(finest.cols, finest.rows);
    const GeometricImage finalRender = renders(finalFinest, supersampleFor(options, finalFinest), job.threads());
    result.miAfter = finestMi(finalRender);
    result.normalizedMiAfter = finestMi.photoEntropy() > 0 ? result.miAfter / finestMi.photoEntropy() : 0;
    result.coverage = finalRender.coverage;
    current.dist = start.dist;
    result.changePx = reprojectionDistance(mesh, start, current).mean;
    const double diagonal = 2 * halfDiagonal(start);
    std::ostringstream why;
    if (finestMi.photoEntropy() < 0.05) {
        why << "the photo is almost uniform (entropy " << finestMi.photoEntropy()
            << " nats): there is nothing in it to align the mesh with";
    } else if (result.miAfter <= result.miBefore + options.minGain) {
        why << "the refinement found no camera that matches the photo better than the start (MI " << result.miBefore
            << " → " << result.miAfter << ")";
    } else if (result.changePx > options.maxChangeShare * diagonal) {
        why << "the refinement moved the mesh by " << result.changePx << " px on average (more than "
            << options.maxChangeShare * 100 << " % of the image diagonal): the start is too far off to trust";
    }
    result.message = why.str();
    result.converged = result.message.empty();
    result.camera = result.converged ? current : start;
    result.ended = current;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace relume::align
