// Session::alignView: the view's camera from a start and the mutual-information refinement.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "align/occlusion.h"
#include "align/overlay.h"
#include "align/reprojection.h"
#include "io/exif_focal.h"
#include "io/image_io.h"
#include "pipeline/alignment.h"
#include "model/light.h"
#include "pipeline/session.h"

namespace relume::pipeline {

const char* alignAgainstName(AlignAgainst a) {
    switch (a) {
        case AlignAgainst::Auto: return "auto";
        case AlignAgainst::Geometry: return "geometry";
        case AlignAgainst::Photos: return "photos";
    }
    return "?";
}

std::optional<AlignAgainst> parseAlignAgainst(std::string_view s) {
    for (auto a : {AlignAgainst::Auto, AlignAgainst::Geometry, AlignAgainst::Photos})
        if (s == alignAgainstName(a)) return a;
    return std::nullopt;
}

namespace {

// Below this share of the view's mesh pixels textured by the other views' photos, their MI is
// measured on too few pixels to be trusted (and cannot see most of the view's misalignment).
constexpr double kMinTexturedShare = 0.3;

// At most this many other views lend a photo (those facing most like the view): more add loading
// time and memory, and pixels that the closest ones miss are rarely seen by farther ones.
constexpr std::size_t kMaxReferenceViews = 6;

// Camera sources written here (model::View::cameraSource).
constexpr std::string_view kPnpSource = "points (PnP)", kMiRefinedSource = "mi refined";

// Whether a view's camera is good enough for other views to be aligned to its photos: a pose
// that is known (not a placeholder from a photo alone) and not only the rough start of picked
// point pairs (a few pixels off; aligned to it, the other view would inherit the error).
bool lendsPhotos(const model::View& v) {
    if (!model::poseAligned(v)) return false;
    return !v.cameraSource.starts_with(kPnpSource) || v.cameraSource.find(kMiRefinedSource) != std::string::npos;
}

// The photo of view `w` to texture the mesh with when aligning `photo`: the one lit most like it
// (shading that differs between the two photos weakens their mutual information), else the
// view's first. The photo's world light is taken at the start camera (its view's own pose may
// still be a placeholder).
const model::Photo* referencePhoto(const model::Project& project, int w, const model::Photo& photo,
                                   const model::Camera& start) {
    const model::Photo* best = nullptr;
    double bestCos = -2;
    const Eigen::Vector3d light = photo.lightLp ? model::lpToWorld(*photo.lightLp, start) : Eigen::Vector3d::Zero();
    for (const auto& p : project.photos) {
        if (p.view != w || p.role == model::PhotoRole::Skipped) continue;
        if (!best) best = &p;
        if (!p.lightLp || !photo.lightLp) continue;
        const double cosine = model::lpToWorld(*p.lightLp, project.views[p.view].camera).dot(light);
        if (cosine > bestCos) {
            bestCos = cosine;
            best = &p;
        }
    }
    return best;
}

}  // namespace

Expected<align::PhotoTexture> Session::alignedPhotos(int view, const model::Photo& photo, const AlignRequest& request,
                                                     AlignReport& report, const Job& job) const {
    align::PhotoTexture aligned;
    if (request.against == AlignAgainst::Geometry) return aligned;
    // The views that lend a photo, those facing most like the start camera first.
    std::vector<std::pair<double, int>> lenders;
    const Eigen::Vector3d axis = report.start.R.row(2).transpose();
    for (int w = 0; w < static_cast<int>(m_project.views.size()); ++w) {
        const model::View& other = m_project.views[static_cast<std::size_t>(w)];
        if (w != view && lendsPhotos(other)) lenders.emplace_back(-other.camera.R.row(2).dot(axis), w);
    }
    std::sort(lenders.begin(), lenders.end());
    for (const auto& [facing, w] : lenders) {
        if (aligned.size() == kMaxReferenceViews) break;
        const model::View& other = m_project.views[static_cast<std::size_t>(w)];
        const model::Photo* p = referencePhoto(m_project, w, photo, report.start);
        if (!p) continue;
        auto otherGray = loadAlignmentPhoto(photoPath(*p));
        if (!otherGray) {  // one unreadable reference does not stop the others
            report.notes.push_back("photo " + std::to_string(p->id) + " of view \"" + other.name +
                                   "\" is not compared with: " + otherGray.error().message);
            continue;
        }
        if (otherGray->cols != other.camera.width || otherGray->rows != other.camera.height) continue;
        aligned.add(m_mesh, other.camera, *otherGray, job.threads());
        report.referencePhotos.push_back(p->id);
    }
    if (request.against == AlignAgainst::Photos && aligned.empty())
        return fail(ErrorCode::TooFewReferences, "no other view is aligned and has a photo to compare with; align one "
                                                 "first, or compare with the mesh's geometry");
    if (aligned.empty()) return aligned;
    // Photos that see little of what this view sees cannot place it: geometry instead (auto).
    const double scale = std::min(1.0, 256.0 / std::max(report.start.width, report.start.height));
    const model::Camera probe = report.start.resampled(std::max(8, static_cast<int>(report.start.width * scale)),
                                                       std::max(8, static_cast<int>(report.start.height * scale)));
    const double share = aligned.texturedShare(m_mesh, probe, job.threads());
    if (share >= kMinTexturedShare) return aligned;
    std::ostringstream m;
    m << "the other views' photos see only " << std::lround(share * 100) << " % of what this view sees "
      << "(at least " << std::lround(kMinTexturedShare * 100) << " % needed)";
    if (request.against == AlignAgainst::Photos)
        return fail(ErrorCode::TooFewReferences, m.str() + "; compare with the mesh's geometry instead");
    report.notes.push_back(m.str() + ": compared with renders of the mesh instead");
    report.referencePhotos.clear();
    return align::PhotoTexture();
}

Expected<AlignReport> Session::alignView(int view, const AlignRequest& request, const Job& outer) {
    const Job job = withProgressEvents(outer);
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size())
        return fail("no view " + std::to_string(view));
    const model::View& v = m_project.views[view];
    if (request.init && request.pairs) return fail("give either a start camera or point pairs, not both");

    // The photo compared with the mesh.
    const model::Photo* photo = nullptr;
    if (request.photoId) {
        photo = m_project.findPhoto(*request.photoId);
        if (!photo) return fail("no photo " + std::to_string(*request.photoId));
        if (photo->view != view) return fail("photo " + std::to_string(*request.photoId) + " belongs to another view");
    } else {
        for (const auto& p : m_project.photos)
            if (p.view == view) {
                photo = &p;
                break;
            }
    }
    if (!photo && (request.refine || request.overlay))
        return fail(ErrorCode::NotFound, "view \"" + v.name + "\" has no photo to align with; add one first", {-1, v.name});

    AlignReport report;
    report.photoId = photo ? photo->id : 0;
    report.start = v.camera;
    report.startFrom = "view";
    if (request.init) {
        if (request.init->width != v.camera.width || request.init->height != v.camera.height)
            return fail("the start camera is for " + std::to_string(request.init->width) + "×" +
                        std::to_string(request.init->height) + " images, but the view's photos are " +
                        std::to_string(v.camera.width) + "×" + std::to_string(v.camera.height));
        report.start = *request.init;
        report.startFrom = "init";
    } else if (request.pairs) {
        auto points = io::meshPoints(*request.pairs, m_mesh);
        if (!points) return std::unexpected(points.error());
        std::vector<align::PointPair> pairs;
        for (std::size_t i = 0; i < points->size(); ++i) pairs.push_back({request.pairs->pairs[i].image, (*points)[i]});
        align::PnpOptions po;
        if (request.pairs->focalPx) po.focalPx = request.pairs->focalPx;
        else if (request.estimateFocal) {
            // Centre the focal search on the EXIF focal when the photo has one.
            const auto exif = photo ? io::exifFocalPixels(photoPath(*photo), v.camera.width, v.camera.height) : std::nullopt;
            po.focalGuessPx = exif ? *exif : v.camera.fx;
        }
        else po.focalPx = v.camera.fx;
        auto pnp = align::cameraFromPairs(pairs, v.camera, po);
        if (!pnp) return std::unexpected(pnp.error());
        report.start = pnp->camera;
        report.startFrom = "points";
        report.pnp = std::move(*pnp);
    }
    report.result = report.start;
    report.hadPose = viewAligned(view);
    report.startChangePx = align::reprojectionDistance(m_mesh, v.camera, report.start).mean;

    std::string source = report.startFrom == "init"     ? "given (a start camera)"
                         : report.startFrom == "points" ? std::string(kPnpSource)
                                                        : v.cameraSource;
    bool changed = report.startFrom != "view";
    if (request.refine) {
        auto gray = loadAlignmentPhoto(photoPath(*photo));
        if (!gray) return std::unexpected(gray.error());
        if (gray->cols != v.camera.width || gray->rows != v.camera.height)
            return fail("photo " + std::to_string(photo->id) + " is not the view's image size");
        auto texture = alignedPhotos(view, *photo, request, report, job);
        if (!texture) return std::unexpected(texture.error());
        const align::PhotoTexture& aligned = *texture;
        align::MiRefineOptions options = aligned.empty() ? request.refineOptions : align::miOptionsAgainstPhotos();
        if (request.levels) options.levels = *request.levels;
        report.against = aligned.empty() ? "geometry" : "photos";
        const align::VertexOcclusion occlusion =
            aligned.empty() ? align::computeOcclusion(m_mesh, {}, job) : align::VertexOcclusion{};
        auto refined = align::refineByMutualInformation(m_mesh, occlusion, *gray, report.start, options, job,
                                                        aligned.empty() ? nullptr : &aligned, m_engine.idRaster());
        report.device = m_engine.idRaster().gpu() ? "gpu" : "cpu";
        if (!refined) return std::unexpected(refined.error());
        report.refinement = *refined;
        if (refined->converged) {
            report.result = refined->camera;
            // A placeholder pose that converged is a pose now.
            if (const auto at = source.find("; " + std::string(model::kPoseNotAligned)); at != std::string::npos)
                source.erase(at, 2 + model::kPoseNotAligned.size());
            source = source == "given" ? std::string(kMiRefinedSource) : source + ", " + std::string(kMiRefinedSource);
            changed = true;
        } else {
            report.result = v.camera;  // the project keeps its last good camera
            changed = false;
        }
    }
    report.totalChangePx = align::reprojectionDistance(m_mesh, v.camera, report.result).mean;

    if (request.overlay) {
        auto image = io::loadLinearImage(photoPath(*photo));
        if (!image) return std::unexpected(image.error());
        const cv::Mat rgb = io::toSrgb8(image->rgb);
        // With a refinement that did not converge, show the start it could not improve on.
        const model::Camera& shown =
            report.refinement && !report.refinement->converged ? report.start : report.result;
        if (auto st = io::writePng8(*request.overlay, align::drawMeshOverlay(rgb, m_mesh, shown, job.threads())); !st)
            return std::unexpected(st.error());
    }
    if (changed) {
        if (auto st = setCamera(view, report.result, source); !st) return std::unexpected(st.error());
        report.saved = true;
    }
    return report;
}

}  // namespace relume::pipeline
