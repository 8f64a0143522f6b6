#pragma once
// Projection of one photo onto the mesh's vertices (METHOD.md "One sample"). A vertex keeps a
// sample from the photo only if all hold: N·E > minCosView (default 0.2, not at grazing view);
// N·L > minCosLight (default 0.05); it is visible from the camera (depth map);
// it is not in cast shadow (shadow map along L); its projection (with distortion)
// lies inside the image, away from the silhouette and from occlusion edges (its bilinear
// footprint would mix another surface), and outside the mask; no channel is saturated.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "base/error.h"
#include "base/job.h"
#include "model/camera.h"
#include "model/color_correction.h"
#include "model/mesh.h"
#include "raster/views.h"
#include "samples/sample_store.h"

namespace relume::samples {

struct ProjectionOptions {
    double saturation = 0.98;  // linear value at or above which a channel counts as clipped
    int depthMapSize = 2048;   // longest side of the camera depth map and the shadow map, pixels
    // Smallest N·E kept. METHOD.md asks N·E > 0; samples seen at more than ~78° from the normal
    // smear one photo pixel over a long stretch of surface and are the first to suffer from a
    // slightly wrong camera, so they are left out.
    double minCosView = 0.2;
    // Smallest N·L kept (METHOD.md: N·L > 0). Near the terminator the pixels around a lit vertex
    // are already in attached shadow, so its bilinear sample would be darkened.
    double minCosLight = 0.05;
    // Keep samples in attached or cast shadow (no N·L or shadow-map test): for the models that fit
    // shadowing themselves, as RTI models do (model::ModelInfo::fitsShadows).
    bool keepShadowed = false;
    cv::Mat mask;              // optional CV_8U at photo size: non-zero pixels are excluded
    // The view's colour correction, applied to each sample after the clipping test on the raw
    // pixels (saturation is a property of the sensor, judged before any correction).
    std::optional<model::ColorCorrection> color;
    // The stored samples span 0..2^rangeExponent (samples/sample_store.h): a correction with
    // gains above 1 keeps its brighter values (rangeExponentFor). A corrected value beyond the
    // range is dropped and counted apart (ProjectionStats::beyondRange).
    int rangeExponent = 0;
    raster::DepthTestOptions depthTest;
};

struct ProjectionStats {
    std::size_t facing = 0;      // N·E > minCosView
    std::size_t visible = 0;     // ... and not hidden from the camera
    std::size_t inImage = 0;     // ... and projected inside the image, off edges and masks
    std::size_t lit = 0;         // ... and N·L > minCosLight, not in cast shadow
    std::size_t saturated = 0;   // lit samples dropped for clipping in the photo (raw pixels)
    std::size_t beyondRange = 0; // lit, unclipped samples that the colour correction took beyond the stored range
    std::size_t kept = 0;
};

// The range exponent that holds every corrected value of raw pixels below `saturation`: the
// smallest e ≥ 0 with the correction's brightest output at most 2^e (at most kMaxRangeExponent).
int rangeExponentFor(const model::ColorCorrection& color, double saturation);

// photo: linear RGB CV_32FC3 at the camera's size; light: world, unit. The photo's size must
// match the camera's (the caller reports a mismatch with file names).
Expected<PhotoSamples> projectPhoto(const model::Mesh& mesh, const model::Camera& camera,
                                    const Eigen::Vector3d& light, const cv::Mat& photo,
                                    int photoId, const ProjectionOptions& options,
                                    const Job& job = Job::quiet(), ProjectionStats* stats = nullptr);

// The parts projectPhoto shares with its GPU twin (samples/gpu_projection.h).
namespace projection {

// How a vertex fared; the first failing test is recorded. (The GPU writes the first six as numbers.)
enum class Outcome : std::uint8_t { Back, Hidden, Outside, Unlit, Saturated, Kept, BeyondRange };

// A lit, unclipped bilinear sample (linear RGB of the photo) made a stored one: the view's colour
// correction applied, then quantised to 16 bits over 0..2^rangeExponent; nullopt when the value
// lies beyond that range.
std::optional<Rgb16> finishSample(const Eigen::Vector3f& value, const ProjectionOptions& options);

// The photo's samples (vertex order) and the statistics from every vertex's outcome and colour.
PhotoSamples assemble(int photoId, const Eigen::Vector3f& center, const Eigen::Vector3f& light,
                      const std::vector<Outcome>& outcome, const std::vector<Rgb16>& colour,
                      const ProjectionOptions& options, ProjectionStats* stats);

}  // namespace projection

}  // namespace relume::samples
