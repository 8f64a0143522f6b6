#pragma once
// Refines a view's camera (pose and focal) by maximising the mutual information between the
// photo and geometric renders of the mesh (Corsini et al. 2009), coarse to fine over image
// scales, with a derivative-free optimiser (OpenCV's downhill simplex, restarted at each scale).
//
// The start is first searched over pan and tilt on a grid at the coarsest scale (see
// MiRefineOptions::gridRangePx). The unknowns are a small change of the start camera, each scaled
// so that one unit moves the image by about one pixel of the current scale, and chosen so that
// they move the image in different ways (a simplex crawls along valleys where two unknowns do
// the same thing):
//   0, 1  pan and tilt about the camera centre (1/f radians): the image shifts;
//   2     roll about the axis (1/r radians, r = half the image diagonal);
//   3, 4  orbit: the centre moves sideways while the camera keeps looking at the point on its
//         axis at the scene depth d, so only parallax changes (points at d ± σ move ±1 px);
//   5     dolly zoom: the centre moves along the axis and the focal follows so that the scale at
//         depth d is kept; only the perspective changes (points at d ± σ, image edge, ±1 px);
//   6     zoom: the focal (a factor exp(1/r) on fx and fy).
// d is the median depth of the mesh in view and σ its spread (at least 5 % of d). Lens distortion
// and the principal point are kept: the photo is undistorted once with the start camera.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "align/geometric_render.h"
#include "align/occlusion.h"
#include "align/photo_texture.h"
#include "base/error.h"
#include "base/job.h"
#include "model/camera.h"
#include "model/mesh.h"

namespace relume::align {

// The pixels MI compares.
//   frame:     the whole photo; pixels the mesh does not cover form their own render bin, so the
//              silhouette counts (objects scanned whole, seen against a background);
//   overlap:   only the pixels the mesh covers in the current render;
//   footprint: a fixed set per scale, the start camera's footprint of the mesh grown by a margin;
//              inside it the silhouette counts, outside nothing does (scene meshes whose ragged
//              borders do not match the photo, and a fixed set cannot be gamed by moving the
//              mesh out of it).
enum class MiRegion { Frame, Overlap, Footprint };
const char* miRegionName(MiRegion r);  // "frame" | "overlap" | "footprint"
std::optional<MiRegion> parseMiRegion(std::string_view s);

struct MiRefineOptions {
    GeometricKind kind = GeometricKind::Combined;
    std::vector<int> levels{256, 512, 1024};  // longest image side at each scale, coarse to fine
    int bins = 32;                            // histogram bins per image
    int supersample = 2;                      // renders anti-aliased at this factor ...
    int supersampleBelow = 400;               // ... at scales whose longest side is below this
    MiRegion region = MiRegion::Frame;        // which pixels MI compares (see MiRegion)
    int footprintMarginPx = 8;                // MiRegion::Footprint: margin around the start's footprint, pixels of each scale
    int maxEvaluations = 250;                 // per simplex run
    double tolerance = 1e-5;                  // a run ends when its simplex's MI values differ less
    int restarts = 3;                         // simplex runs per scale ...
    int finestRestarts = 2;                   // ... and at the finest, where renders cost most
    double initialStepPx = 4;                 // simplex size at the coarsest scale, its pixels
    // Before the simplex at the coarsest scale, pan and tilt are searched on a grid (± range,
    // step, in its pixels): a facade's repeated windows give MI side peaks a few window widths
    // apart, and a rotation of a few degrees moves the image further than the main peak is wide.
    double gridRangePx = 20, gridStepPx = 2;
    bool refineFocal = true;
    double minCoverage = 0.01;  // share of the frame the mesh must cover at the start
    // The start is "not converged" when the refinement moves the mesh's vertices further than
    // this share of the image diagonal on average, or does not raise MI by minGain.
    double maxChangeShare = 0.15;
    double minGain = 1e-4;  // nats: a smaller rise of MI is no evidence of a better camera
};

// The defaults when the photo is compared with aligned photos (photo_texture.h) instead of with
// geometric renders: photo against photo has one sharp peak of MI, so two scales and one simplex
// run each reach a tenth of a pixel (docs/method.md "Alignment"), in a quarter of the renders; only the
// overlap counts (pixels no aligned photo sees carry nothing to compare).
MiRefineOptions miOptionsAgainstPhotos();

struct MiLevelReport {
    int width = 0, height = 0;
    int evaluations = 0, runs = 0;
    double miStart = 0, miEnd = 0;
};

struct MiRefineResult {
    model::Camera camera;  // the refined camera (the start camera when not converged)
    model::Camera ended;   // where the refinement ended, converged or not (for diagnosis)
    bool converged = false;
    std::string message;   // why not converged
    double miBefore = 0, miAfter = 0;  // nats, at the finest scale
    double normalizedMiAfter = 0;      // MI / photo entropy, 0..1
    int evaluations = 0;
    double changePx = 0;               // mean vertex displacement start → refined, full resolution
    double coverage = 0;               // share of the frame the mesh covers, refined camera
    double seconds = 0;
    std::vector<MiLevelReport> levels;
};

// photoGray: the photo as taken (distorted), 8-bit grey, at the camera's full resolution.
// `aligned`: photos of other views already aligned to the mesh; when given (and not empty) the
// photo is compared with the mesh textured by them instead of with geometric renders
// (options.kind and `occlusion` are then unused and may be empty; see photo_texture.h).
// `raster`: where the renders rasterise the mesh (the CPU by default; the GPU's ids are the
// same, so is the result).
// Fails (no result) when the mesh does not appear in the photo from the start camera.
Expected<MiRefineResult> refineByMutualInformation(const model::Mesh& mesh, const VertexOcclusion& occlusion,
                                                   const cv::Mat& photoGray, const model::Camera& start,
                                                   const MiRefineOptions& options = {},
                                                   const Job& job = Job::quiet(),
                                                   const PhotoTexture* aligned = nullptr,
                                                   const raster::IdRaster& raster = raster::IdRaster());

// Depth of the mesh in view, for the parameterisation above.
struct SceneDepth {
    double median = 0;  // 0: the mesh is not in view
    double spread = 0;
};
SceneDepth sceneDepth(const model::Mesh& mesh, const model::Camera& camera);

// The camera for the parameter vector described in the file comment (7 values), at a scale
// whose focal is fLevel and half-diagonal rLevel; exposed for tests.
model::Camera perturbedCamera(const model::Camera& base, const double* x, double fLevel, double rLevel,
                              const SceneDepth& depth);

}  // namespace relume::align
