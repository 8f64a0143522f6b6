#pragma once
// The next light (METHOD.md "Coverage and the next light", paper 4.2). Every vertex visible from
// the view votes, with weight gap / 2, for the light L* that would fill the middle of its largest
// angular gap; votes are binned 36 × 36 over azimuth and polar angle in the view's camera frame;
// the 10 heaviest bins' mean directions are then scored by simulating each: its shadow map, and for
// every visible vertex it lights, how far the sample it would give lies from the vertex's existing
// ones (SuggestMeasure: METHOD's θ distance, or the default angle between lights). With candidates
// (a dome), the candidates are scored instead.
// Samples of every view's photos count. Directions are world-frame unit vectors towards the light.
#include <Eigen/Core>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "model/camera.h"
#include "model/mesh.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "raster/gpu_rasterizer.h"
#include "samples/sample_store.h"

namespace relume::suggest {

// How far a simulated sample lies from a vertex's existing ones, and how the vertices' gains make a
// candidate's score.
enum class SuggestMeasure {
    // The angle between the candidate and the nearest light that gave the vertex a kept sample (at
    // most π/2; a vertex without a sample gains π/2), averaged over the vertices the candidate
    // lights (counted as at least 5 % of the visible vertices). The default: on the mini-dome experiment it beats random orders where the paper's
    // measure does not (docs/method.md "Next light").
    LightAngle,
    // METHOD.md and the paper: the distance in θ = ∠(R, E) to the vertex's closest sample angle
    // (clamped to θ_max), summed over the vertices the candidate lights.
    Reflection,
    // How much nearer the light brings each vertex's lit directions to a light that sampled it, on
    // average over probe directions spread over the lamp's reach (suggest/coverage_measure.h),
    // averaged over the visible vertices. Scored on the CPU.
    Coverage,
};

struct SuggestOptions {
    // pipeline::Session::suggestLight chooses Coverage for free suggestions unless asked otherwise.
    SuggestMeasure measure = SuggestMeasure::LightAngle;
    double margin = std::numbers::pi / 4;  // anchor θ_max = ∠(E, N) + margin
    int azimuthBins = 36, polarBins = 36;
    int representatives = 10;  // heaviest bins scored by simulation
    // Without candidates, with the light measure: also this many directions spread evenly over the
    // lamp's reach (a golden spiral above minElevationDeg, or the whole hemisphere facing the
    // camera), scored beside the voted bins. The votes come from θ gaps; the light measure also
    // wants lights that are far from every light taken, which no vertex's θ gap points at.
    int spreadCandidates = 80;
    // The coverage measure: its probe directions, and the most visible vertices it scores.
    int coverageProbes = 128;
    std::size_t coverageVertices = 30000;
    int shadowMapSize = 1024;
    int depthMapSize = 1024;
    double minCosLight = 0.05;  // a simulated sample needs N·L above this (as the projection)
    double minCosView = 0.2;    // a vertex votes and scores only when N·E is above this
    // Where a lamp can be: at least this elevation in the view's frame (degrees above the plane
    // through the object facing the camera; docs/method.md "Next light"). A voted direction below it is
    // moved up to it (same azimuth); candidates below it are left out. NaN: anywhere.
    double minElevationDeg = std::numeric_limits<double>::quiet_NaN();
};

struct Candidate {
    Eigen::Vector3d world;  // unit
    std::string name;       // for candidates from a file: its entry's name
    int index = -1;         // in the candidates given; −1 for a voted bin
};

struct ScoredLight {
    Candidate light;
    double score = 0;      // the ranking, radians: Reflection: Σ over lit visible vertices of the θ distance to
                           // their closest sample; LightAngle: the mean over them (counted as at least 5 %
                           // of the visible vertices) of the light's angle gain
    double meanGainDeg = 0;  // Σ gains / visible vertices, degrees: the expected gain per vertex
    std::size_t lit = 0;     // visible vertices it lights
    double votes = 0;        // vote weight of its bin (voted bins only)
};

struct SuggestResult {
    std::vector<ScoredLight> ranked;  // best first
    std::size_t visible = 0;          // vertices of the view that vote and score
    double meanGapDeg = 0;            // mean largest gap of those vertices
    // Out of the lamp's reach (SuggestOptions::minElevationDeg): voted directions moved up to the
    // limit, and candidates left out.
    std::size_t movedUp = 0, leftOut = 0;
};

struct ViewSamples;
struct LightOrder;

// The scoring on the GPU (suggest/gpu_scoring.cpp): each candidate's shadow map rasterised and
// every voting vertex scored by a compute shader (shaders/score_lights.comp) with the CPU's
// arithmetic; the sums are the CPU's, in vertex order.
class GpuScorer {
public:
    static Expected<GpuScorer> create(gpu::Context& context);
    // The view's samples, uploaded once per suggestion.
    Status prepare(const model::Mesh& mesh, const ViewSamples& samples);
    // Per voting vertex: its gain (0 when unlit) and whether the light reaches it. nearer: the
    // photos nearest the light first (the light measure only).
    Status score(const model::Mesh& mesh, const Eigen::Vector3f& light, const SuggestOptions& options,
                 const LightOrder& nearer, std::vector<float>& partial, std::vector<std::uint8_t>& lit);

private:
    GpuScorer(gpu::Context& context, raster::GpuRasterizer rasterizer, gpu::ComputeProgram program)
        : m_context(&context), m_rasterizer(std::move(rasterizer)), m_program(std::move(program)) {}
    gpu::Context* m_context;
    raster::GpuRasterizer m_rasterizer;
    gpu::ComputeProgram m_program;
    raster::GpuMesh m_mesh;
    std::size_t m_count = 0;
    std::uint32_t m_photoWords = 0;
    gpu::Buffer m_vertices{gpu::NoCreate}, m_eyes{gpu::NoCreate}, m_thetaMax{gpu::NoCreate},
        m_offsets{gpu::NoCreate}, m_angles{gpu::NoCreate}, m_photoBits{gpu::NoCreate};
};

// view: the view's camera. candidates: score these instead of the voted bins. gpu: score on it.
Expected<SuggestResult> suggestLights(const model::Mesh& mesh, const samples::SampleStore& store,
                                      const model::Camera& view, const SuggestOptions& options = {},
                                      const std::optional<std::vector<Candidate>>& candidates = std::nullopt,
                                      const Job& job = Job::quiet(), GpuScorer* gpu = nullptr);

}  // namespace relume::suggest
