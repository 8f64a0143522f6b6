#pragma once
// The acquisition session: the one API that the CLI and the studio both drive. It owns the
// project of record, its mesh, the sample store and the moments, and keeps the project folder
// consistent: every change is validated first, files are copied before the manifest that names
// them is saved atomically, and a failure removes what it copied, so the folder is always either
// the old or the new state.
//
// Incremental use (the studio, one photo at a time):  addPhotos → ingest(photo) → fit result.
// Batch use (the CLI):                                 addPhotos ... → fit(job).
// Long calls take a Job for progress and cancellation; a cancelled call leaves the project as
// it was (it throws relume::Cancelled, caught at the top of the run).
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "align/mi_refine.h"
#include "align/pnp.h"
#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "fit/gpu_basis_fitter.h"
#include "fit/gpu_fitter.h"
#include "io/mesh_io.h"
#include "io/point_pairs.h"
#include "io/project_lock.h"
#include "model/project.h"
#include "pipeline/color_calibration.h"
#include "samples/gpu_moments.h"
#include "samples/gpu_normal_equations.h"
#include "render/gpu_relight_renderer.h"
#include "samples/gpu_projection.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "samples/projection.h"
#include "samples/sample_store.h"
#include "suggest/next_light.h"

namespace relume::pipeline {

// How the photos of one add-photo call get their lights (lp frame of their view).
struct LightSource {
    std::optional<Eigen::Vector3d> fixed;         // --light X,Y,Z for every photo
    std::optional<std::filesystem::path> lpFile;  // --lp FILE, matched by base name
};

struct AddPhotosResult {
    std::vector<int> ids;
    std::vector<std::string> notes;  // .lp quirks and the like
};

// One photo's light from the chrome sphere(s) of its view.
struct LightDetection {
    int photo = 0;
    std::string file;
    model::LightStatus status = model::LightStatus::Failed;
    double confidence = 0;
    std::string message;
    // The view's camera frame, lp convention (model/light.h); set for ok and doubtful detections.
    std::optional<Eigen::Vector3d> lightLp;
    double disagreementDeg = 0;            // between spheres, when there are several
    std::vector<std::optional<Eigen::Vector2d>> highlights;  // per sphere, pixels; absent: none found
};

struct LpImport {
    std::size_t matched = 0;
    std::vector<std::string> notes;
};

// What sample propagation did in a fit (samples/propagation.h).
struct PropagationReport {
    bool enabled = false;
    std::size_t receivers = 0, samples = 0;  // vertices given samples; samples borrowed
    int iterations = 0;
    bool converged = true;
    // Fitted vertices without the borrowed samples and with them (a full fit computes both).
    std::size_t fittedWithout = 0, fittedWith = 0;
};

// What the projection's rules did with one photo's vertices (samples/projection.h): facing,
// visible, in the image, lit; of the lit, clipped in the photo, taken beyond the stored range by the
// colour correction, kept.
struct PhotoSampleCounts {
    int photo = 0;
    samples::ProjectionStats counts;
    std::size_t dropped() const { return counts.saturated + counts.beyondRange; }
    // Worth telling the user: more than 1 % of its lit samples, and at least 10, dropped for their
    // colour.
    bool notable() const { return dropped() >= 10 && 100 * dropped() > counts.lit; }
};

struct FitSummary {
    std::size_t photosUsed = 0, photosProjected = 0, photosFromCache = 0, photosFailed = 0;
    // Fit photos left out because their view's pose is still a placeholder (not aligned yet).
    std::size_t photosUnaligned = 0;
    std::size_t photosProjectedGpu = 0;  // of photosProjected, on the GPU
    std::size_t samples = 0;
    std::size_t fitted = 0, underDetermined = 0, unobserved = 0;
    std::size_t sampleStoreBytes = 0;
    std::string device = "cpu";  // where the fit ran: "cpu" | "gpu"
    PropagationReport propagation;
    std::vector<std::string> notes;  // e.g. the views left out until they are aligned
    std::vector<PhotoSampleCounts> sampleCounts;  // per photo used, in the manifest's order
};

// How well a view's visible vertices are covered (METHOD.md "Coverage"): visible = facing the
// view's camera and not hidden in its depth map. Gaps in degrees.
struct ViewCoverage {
    std::string view;
    std::size_t visible = 0, fitted = 0, underDetermined = 0, unobserved = 0;
    double medianGapDeg = 0, p90GapDeg = 0, maxGapDeg = 0;
    // The view is covered "enough" (README "Coverage") when at least kEnoughFittedShare of its
    // visible vertices are fitted and the 90th percentile of their largest gap is at most
    // kEnoughGapDeg; `verdict` says which part is missing otherwise.
    static constexpr double kEnoughFittedShare = 0.95, kEnoughGapDeg = 20.0;
    bool enough = false;
    std::string verdict;
};

// Sets enough and verdict from the counts and gaps.
void judgeCoverage(ViewCoverage& c);

// What the refinement compares the photo with (README "Alignment"):
//   geometry: geometric renders of the mesh (refineOptions.kind);
//   photos:   the mesh textured by a photo of each other view whose pose is known well (not a
//             placeholder from a photo alone, not only the rough start of point pairs);
//   auto:     photos when another view is aligned and has a photo, else geometry.
enum class AlignAgainst { Auto, Geometry, Photos };
const char* alignAgainstName(AlignAgainst a);  // "auto" | "geometry" | "photos"
std::optional<AlignAgainst> parseAlignAgainst(std::string_view s);

// One alignment of a view's camera to the mesh (README "Alignment"): a start (the view's camera,
// a given camera, or point pairs solved by PnP), then optionally the MI refinement.
struct AlignRequest {
    std::optional<int> photoId;            // the photo compared with the mesh; default: the view's first
    std::optional<model::Camera> init;     // start from this camera
    std::optional<io::PointPairsFile> pairs;  // or from these picked pairs
    bool estimateFocal = false;            // pairs: estimate the focal (else the view's, or the file's)
    bool refine = true;                    // mutual-information refinement
    AlignAgainst against = AlignAgainst::Auto;
    // Geometry: the whole search (kind, region, levels ...). Photos: the search is
    // align::miOptionsAgainstPhotos(), with `levels` when given.
    align::MiRefineOptions refineOptions;
    std::optional<std::vector<int>> levels;  // image scales; default: the comparison's own
    std::optional<std::filesystem::path> overlay;  // PNG: mesh edges over the photo, final camera
};

struct AlignReport {
    int photoId = 0;
    std::string startFrom;                 // "view" | "init" | "points"
    model::Camera start, result;           // result: what the view has now
    std::optional<align::PnpResult> pnp;
    std::optional<align::MiRefineResult> refinement;
    std::string against;                   // the refinement's comparison: "geometry" | "photos"
    std::vector<int> referencePhotos;      // photos: the ids of the aligned photos compared with
    std::string device = "cpu";            // where the refinement's renders were rasterised: "gpu" | "cpu"
    std::vector<std::string> notes;        // e.g. why auto compared with geometry after all
    double startChangePx = 0;              // start vs the view's previous camera, mean vertex distance
    double totalChangePx = 0;              // result vs the previous camera
    bool hadPose = true;                   // false: the previous camera was a placeholder (the changes mean nothing)
    bool saved = false;                    // false: not converged, the view kept its camera
};

// A view's colour calibration: the chart photo is one of the view's photos or a separate file
// (copied into the project's charts/ folder).
struct ViewColorRequest {
    std::optional<int> photoId;
    std::optional<std::filesystem::path> file;
    ColorRequest color;
    // Mask the chart out of the view's projections; default: when the chart photo is one of the
    // view's photos (the chart stayed in the scene), not for a separate chart photo.
    std::optional<bool> maskChart;
};

// The next light for a view: voted and simulated, or the best of candidate directions (.lp).
struct SuggestRequest {
    std::optional<std::filesystem::path> candidates;  // rank these (lp frame of the view)
    bool excludeUsed = false;                          // leave out candidates within 1° of a photo's light
    // The lowest elevation a lamp can reach in the view's frame, degrees (README "Next light").
    // Default: kHandHeldMinElevationDeg without candidates (a hand-held lamp, on the camera's side,
    // above the table), none with them (a dome's lights are where they are).
    std::optional<double> minElevationDeg;
    static constexpr double kHandHeldMinElevationDeg = 10.0;
    // How candidates are scored. Default: the coverage measure without candidates (designed and
    // measured for a hand-held lamp), the light measure with them (the mini-dome's figures).
    std::optional<suggest::SuggestMeasure> measure;
    suggest::SuggestOptions options;  // its `measure` is replaced by the one above
};

struct SuggestReport {
    suggest::SuggestResult result;
    std::vector<std::string> notes;
};

// How a session opens its project. One writer at a time (io/project_lock.h): a writing session
// holds the project's lock from open to end, and reads the manifest once it has it.
struct OpenOptions {
    bool write = true;                // false: read only, takes no lock and saves nothing
    std::string command = "relume";  // what the writer does, for a second writer's message
    double waitSeconds = 5;           // how long to wait while another process writes the project
};

class Session {
public:
    // Creates the project folder (must not exist or be empty) with a copy of the mesh.
    static Expected<Session> create(const std::filesystem::path& folder,
                                    const std::filesystem::path& meshFile,
                                    const model::Settings& settings = {}, const OpenOptions& options = {});
    static Expected<Session> open(const std::filesystem::path& folder, const OpenOptions& options = {});
    // Opened for writing (holds the lock). A read-only session computes (fits, renders, suggests)
    // but every change to the project fails, and photo states it learns are not saved.
    bool writable() const { return m_lock.has_value(); }

    const std::filesystem::path& folder() const { return m_folder; }
    const model::Project& project() const { return m_project; }
    const model::Mesh& mesh() const { return m_mesh; }
    const io::MeshReport& meshReport() const { return m_meshReport; }
    const samples::SampleStore& store() const { return m_store; }

    // A view by name, or by index when the text is a number.
    Expected<int> resolveView(const std::string& nameOrIndex) const;
    Expected<int> addView(const model::Camera& camera, std::string name);
    // Replaces a view's camera (an import, a PnP start, an MI refinement). The camera must be for
    // the view's image size; the view's photos are re-projected at the next fit (the sample cache
    // is keyed by the camera). Nothing changes on failure.
    Status setCamera(int view, const model::Camera& camera, std::string source);
    // Aligns the view's camera (see AlignRequest). When the refinement does not converge the
    // view keeps its previous camera and the report says why (saved = false); hard failures
    // (unreadable photo, degenerate pairs, no mesh in view) are errors. Either way nothing
    // changes in the project unless saved.
    Expected<AlignReport> alignView(int view, const AlignRequest& request, const Job& job = Job::quiet());
    // Checks every photo (readable, same size as the view's camera, a valid light), then copies
    // them in and saves; all or nothing.
    Expected<AddPhotosResult> addPhotos(int view, const std::vector<std::filesystem::path>& files,
                                        const LightSource& lights, model::PhotoRole role,
                                        const Job& job = Job::quiet());
    // The reflectance model of the next fits; the domain is kept when not given. A selection is
    // the record of `fit --model auto`; choosing a model by hand clears it.
    Status setModel(model::ReflectanceModel m, std::optional<model::FitDomain> domain = std::nullopt,
                    std::optional<model::ModelSelection> selection = std::nullopt);

    // Sample propagation for the next fits (README "Propagation"); saved in the project.
    Status setPropagation(const model::PropagationSettings& settings);
    // What propagation did in the last fit or ingest.
    const PropagationReport& propagationReport() const { return m_propagationReport; }

    // Colour calibration (README "Colour calibration"). calibrateColor measures the chart, fits
    // the correction and stores it in the view; the view's photos are re-projected at the next
    // fit. On any failure the view keeps its previous correction. clearColor removes it.
    Expected<ColorReport> calibrateColor(int view, const ViewColorRequest& request, const Job& job = Job::quiet());
    Status clearColor(int view);

    // Chrome spheres. findSpheres detects the outlines on a photo of the view (the given one, or
    // its first) and stores them; setSpheres stores outlines the user gives.
    Expected<std::vector<model::SphereOutline>> findSpheres(int view, std::optional<int> photoId = std::nullopt);
    Status setSpheres(int view, std::vector<model::SphereOutline> spheres);
    // Lights from the spheres for the view's photos whose light did not come from the user (or
    // every photo of the view with `all`); doubtful and failed photos are flagged, never used.
    Expected<std::vector<LightDetection>> detectLights(int view, bool all = false, const Job& job = Job::quiet());
    // A light set by hand, lp frame of the photo's view.
    Status setLight(int photoId, const Eigen::Vector3d& lightLp);
    // The view's lights as an .lp file (photos with a usable light), and the other way round:
    // photos of the view take the light of the .lp entry with their file name.
    Status exportLp(int view, const std::filesystem::path& path) const;
    Expected<LpImport> importLp(int view, const std::filesystem::path& path);

    // Brings the sample store up to date for every fit photo with a light: loads valid cache
    // entries, projects the others (and caches them). Photos that cannot be read are marked
    // failed in the manifest, with the reason. Photos of a view whose pose is a placeholder
    // (viewAligned false) are left out, with a note (fit fails when they are all the fit photos
    // there are, naming the views to align).
    Expected<FitSummary> updateSamples(const Job& job = Job::quiet());
    // Whether the view's camera is placed relative to the mesh (not a placeholder made from a
    // photo alone, model::poseAligned); only such views feed the fit, suggestions and validation.
    bool viewAligned(int view) const { return model::poseAligned(m_project.views.at(view)); }
    // Fails, naming the view and how to align it, when its pose is a placeholder.
    Status requireAligned(int view) const;
    // The note for `count` photos of an unaligned view left out ("fit", "control").
    std::string unalignedNote(int view, std::size_t count, std::string_view role) const;
    // updateSamples, then the moments and the per-vertex fit of the project's model.
    Expected<fit::FitResult> fit(const Job& job = Job::quiet(), FitSummary* summary = nullptr,
                                 const fit::FitOptions& options = {});
    // Runs the projection of photos, full rebuilds of the moments and the per-vertex fit on this
    // GPU context from now on (compiles the shaders; the context must outlive the session and be
    // current on the calling thread). Without it: the CPU. A photo the GPU cannot take (beyond
    // its storage-block limit) is projected on the CPU, with a notice.
    Status useGpu(gpu::Context& context, const fit::GpuFitOptions& options = {});
    // The fitted model relit from a camera (render/relight_renderer.h), on the GPU when one is in
    // use (falling back to the CPU, with a notice, if the GPU render fails).
    render::RenderResult renderRelit(const fit::FitResult& fit, const model::Camera& camera, const Eigen::Vector3d& light,
                                     const render::RenderOptions& options, const Job& job = Job::quiet()) const;
    // Incremental: project one photo, add it to the moments and refit, O(vertices).
    Expected<fit::FitResult> ingest(int photoId, const Job& job = Job::quiet());

    // The next light for the view (README "Next light"); brings the samples up to date first and
    // changes nothing in the project.
    Expected<SuggestReport> suggestLight(int view, const SuggestRequest& request, const Job& job = Job::quiet());

    // Coverage of one view by all samples so far (every view's photos count).
    // With `image`, also writes the view's coverage image there (PNG, render/coverage_image.h).
    ViewCoverage coverage(int view, const fit::FitResult& fit, const Job& job = Job::quiet(),
                          const std::filesystem::path* image = nullptr) const;

    std::filesystem::path photoPath(const model::Photo& p) const { return m_folder / p.file; }
    // Refuses an output path on the project's own files (io::checkOutputPath): every file a
    // command writes for the user is checked with it before anything is written.
    Status checkOutput(const std::filesystem::path& output, const std::string& option,
                       const std::filesystem::path& allowed = {}) const;
    // Projection settings for a photo of `view`, with its spheres masked out.
    samples::ProjectionOptions projectionOptions(int view) const;

private:
    // alignView's photos to compare with (AlignRequest::against): a photo of each other view that
    // lends one, unless they texture too little of what the start camera sees (then none, with
    // a note in `report`, or an error when photos were asked for).
    Expected<align::PhotoTexture> alignedPhotos(int view, const model::Photo& photo, const AlignRequest& request,
                                                AlignReport& report, const Job& job) const;
    Session() = default;
    Status save();
    // Forgets the in-memory samples of a view's photos (its camera or colours changed).
    void dropSamplesOfView(int view);
    std::uint64_t cacheKey(const model::Photo& p) const;
    std::filesystem::path cachePath(const model::Photo& p) const;
    // Projects one photo (or loads it from the cache); sets *fromCache, and *onGpu when given.
    Expected<samples::PhotoSamples> samplesFor(const model::Photo& p, const Job& job, bool* fromCache,
                                               bool* onGpu = nullptr);

    std::filesystem::path m_folder;
    std::optional<io::ProjectLock> m_lock;  // held by writing sessions
    model::Project m_project;
    model::Mesh m_mesh;
    io::MeshReport m_meshReport;
    std::uint64_t m_meshFingerprint = 0;
    samples::SampleStore m_store;
    std::map<int, samples::ProjectionStats> m_sampleCounts;  // by photo id, as projected or cached
    // The accumulated normal equations of the project's model, kept between refits: the moments
    // for the polynomial models in linear RGB (the GPU's path too), the general normal equations
    // for every other model and domain.
    samples::Moments m_moments;   // its storage is reused
    samples::NormalEquations m_equations;
    bool m_momentsValid = false;  // the active one matches m_store and the project's model
    bool usesMoments() const;
    // Sets m_mesh.frameNormals from Settings::frame (the first view's axis, or none).
    void updateBasisFrame();
    // Sample propagation: the borrowed samples last computed, whether the active accumulators
    // hold them, the 1-ring (computed on first use) and each view's seen vertices (dropped with
    // the view's samples).
    samples::Propagation m_propagation;
    bool m_borrowedIn = false;
    PropagationReport m_propagationReport;
    model::VertexRings m_rings;
    std::vector<std::vector<bool>> m_seen;
    const std::vector<bool>& seenBy(int view, int threads);
    // Takes the borrowed samples out of the active accumulators (before the store changes).
    void withdrawBorrowed(int threads);
    // Computes the propagation on the current store and adds it to the active accumulators.
    void lendSamples(const Job& job);
    std::optional<fit::GpuFitter> m_gpuFitter;
    std::optional<fit::GpuBasisFitter> m_gpuBasisFitter;  // the basis models' fit
    std::optional<samples::GpuMoments> m_gpuMoments;
    std::optional<samples::GpuNormalEquations> m_gpuEquations;
    std::optional<samples::GpuProjector> m_gpuProjector;
    mutable std::optional<render::GpuRelightRenderer> m_gpuRenderer;  // keeps the mesh resident
    std::optional<suggest::GpuScorer> m_gpuScorer;
    raster::IdRaster m_idRaster;  // the alignment's renders: the GPU after useGpu, else the CPU
    fit::GpuFitOptions m_gpuOptions;
    // The active accumulators rebuilt from the store if stale, on the GPU when one is in use
    // unless `onCpu` (after the GPU failed at them).
    Status refreshMoments(const Job& job, bool onCpu = false);
    // One photo's fresh samples into the accumulators, its old ones (when it had some) out first:
    // on the GPU when the session has one. A GPU failure leaves the accumulators to be rebuilt.
    void replacePhotoSums(const samples::PhotoSamples* old, const samples::PhotoSamples& fresh, const Job& job);
    // The per-vertex fit of the active accumulators, the moments on the GPU when one is in use.
    Expected<fit::FitResult> fitMoments(const fit::FitOptions& options, const Job& job);
};

bool isFitCandidate(const model::Photo& p);

}  // namespace relume::pipeline
