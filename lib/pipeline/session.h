#pragma once
// The acquisition session: the one API that the CLI and the studio both drive. It owns the
// project of record, its mesh, the sample store and the moments, and keeps the project folder
// consistent.
//
// Incremental use (the studio, one photo at a time):  addPhotos → ingest(photo) → fit result.
// Batch use (the CLI):                                 addPhotos ... → fit(job).
// Long calls take a Job for progress and cancellation; a cancelled call leaves the project as
// it was (it throws relume::Cancelled, caught at the top of the run).
//
// Threads. One thread owns a Session (the worker: the CLI's main thread, the studio's pipeline
// thread) and is the only one to call its methods, project() and mesh() included: their
// references point into live state that the next call changes. Any other thread reads the
// Snapshots board (snapshots(): take the shared pointer on the worker once, then read it from
// anywhere): an immutable copy of the project after every committed change and of the model
// (coefficients, states, version) after every fit, never a reference into the Session. Events
// (subscribe) are delivered on the worker, in order, synchronously; a GUI posts them onward
// (EventQueue, a queued signal). The Session moves between threads only while no call runs.
//
// Changes. Every change to the project goes through one commit (commit() below): the new
// manifest is saved atomically, the files it brings in or takes out are in place, the change is
// appended to the journal (io/journal.h) and its events are published; when any step fails,
// everything is rolled back and project.json is byte for byte as it was. Each user command is
// one journal entry that undo() takes back exactly (project.json and the photo files) and
// redo() reapplies; removed files wait in the project's trash until purgeTrash().
#include <Eigen/Core>
#include <chrono>
#include <functional>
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
#include "io/file_digest.h"
#include "io/mesh_io.h"
#include "io/point_pairs.h"
#include "io/image_io.h"
#include "io/journal.h"
#include "io/project_lock.h"
#include "model/project.h"
#include "pipeline/color_calibration.h"
#include "pipeline/compute_engine.h"
#include "pipeline/events.h"
#include "pipeline/snapshots.h"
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
    // The view is covered "enough" (docs/method.md "Coverage") when at least kEnoughFittedShare of its
    // visible vertices are fitted and the 90th percentile of their largest gap is at most
    // kEnoughGapDeg; `verdict` says which part is missing otherwise.
    static constexpr double kEnoughFittedShare = 0.95, kEnoughGapDeg = 20.0;
    bool enough = false;
    std::string verdict;
};

// Sets enough and verdict from the counts and gaps.
void judgeCoverage(ViewCoverage& c);

// What the refinement compares the photo with (docs/method.md "Alignment"):
//   geometry: geometric renders of the mesh (refineOptions.kind);
//   photos:   the mesh textured by a photo of each other view whose pose is known well (not a
//             placeholder from a photo alone, not only the rough start of point pairs);
//   auto:     photos when another view is aligned and has a photo, else geometry.
enum class AlignAgainst { Auto, Geometry, Photos };
const char* alignAgainstName(AlignAgainst a);  // "auto" | "geometry" | "photos"
std::optional<AlignAgainst> parseAlignAgainst(std::string_view s);

// One alignment of a view's camera to the mesh (docs/method.md "Alignment"): a start (the view's camera,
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
    // The lowest elevation a lamp can reach in the view's frame, degrees (docs/method.md "Next light").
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
    EventHandler events;              // subscribed from the start: sees the notices of the open itself
    // Read only: a project from a newer Relume is opened for the fields this version knows (a
    // warning says so) instead of refused. Ignored for writing, which always refuses it.
    bool readNewerSchema = false;
};

class Session {
public:
    // Creates the project folder (must not exist or be empty) with a copy of the mesh.
    static Expected<Session> create(const std::filesystem::path& folder,
                                    const std::filesystem::path& meshFile,
                                    const model::Settings& settings = {}, const OpenOptions& options = {});
    static Expected<Session> open(const std::filesystem::path& folder, const OpenOptions& options = {});
    // Done by open for writing, with the lock held (and by `check --repair`): a change whose process
    // died before its journal entry (io::PendingChange) is taken back, and photo copies of an
    // unfinished addition removed. What was done, in words ("" when nothing).
    static Expected<std::string> recoverInterruptedChange(const std::filesystem::path& folder,
                                                          const std::vector<io::JournalEntry>& journal);
    // Deletes the GPU models its snapshots' holders have let go of (on the worker's context).
    ~Session();
    Session(Session&&) = default;
    Session& operator=(Session&&) = default;
    // Opened for writing (holds the lock). A read-only session computes (fits, renders, suggests)
    // but every change to the project fails, and photo states it learns are not saved.
    bool writable() const { return m_lock.has_value(); }

    const std::filesystem::path& folder() const { return m_folder; }
    // The live project: the worker's own reference (see "Threads"); other threads read snapshots().
    const model::Project& project() const { return m_project; }
    // The board other threads read (see "Threads"); shared, so it outlives the Session for them.
    std::shared_ptr<const Snapshots> snapshots() const { return m_snapshots; }
    // Events to `handler`, on the worker, in order, until unsubscribe(id). Handlers must not call
    // back into the Session.
    int subscribe(EventHandler handler);
    void unsubscribe(int id);

    // ---- Commands: each is one journal entry that undo() takes back (see "Changes") ----
    // Removes photos: their files move to the project's trash, their samples leave the model at
    // the next fit. All or nothing; an unknown id fails naming it.
    Status removePhotos(const std::vector<int>& ids);
    // Sets the photos' role (fit, control or skipped).
    Status setRole(const std::vector<int>& ids, model::PhotoRole role);
    // Removes a view with its photos (files to the trash) and its colour chart copy; later views
    // move down one index.
    Status removeView(int view);
    // Clears a photo's light: it waits for a light again (found on the spheres, set or imported).
    Status clearLight(int photoId);
    // Records the size and SHA-256 of photos imported before Relume kept them (`check --repair`):
    // one derived journal entry; photos that already have a digest keep theirs.
    Status recordPhotoDigests(const std::vector<std::pair<int, io::FileDigest>>& digests);
    // Takes back the newest command in effect; fails (NothingToUndo) when there is none, and
    // (UndoUnavailable) when the files it needs were purged or project.json was changed outside
    // the journal. Nothing changes when it fails. Returns the undo's journal entry.
    Expected<io::JournalEntry> undo();
    // Reapplies the newest command undone, when no other command came after its undo.
    Expected<io::JournalEntry> redo();
    // Runs `body` (calls of this session that change the project) as one change: one journal
    // entry named `command`, undone as a whole, and all or nothing: when `body` fails (or throws,
    // a cancellation) every change it made is taken back and project.json is as it was. Events
    // are published once it is committed. Nested calls join the outer one.
    Status inOneEntry(const std::string& command, const std::string& summary, const nlohmann::json& args,
                      const std::function<Status()>& body);

    // The command entry undo() would take back, the one redo() would reapply, the newest entry of
    // any kind; 0 for none (a read-only session knows no journal).
    std::int64_t nextUndo() const;
    std::int64_t nextRedo() const;
    std::int64_t lastJournalSeq() const { return m_journal.empty() ? 0 : m_journal.back().seq; }
    // The journal, oldest first (read from the project folder).
    Expected<std::vector<io::JournalEntry>> history() const;
    // Deletes the trash: the files removed photos and undone additions left there. The commands
    // that need them can no longer be undone (or redone). Returns the number of files deleted.
    Expected<std::size_t> purgeTrash();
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

    // Scoring candidates (model_selection.h): the model of the in-memory project only, never
    // saved (commits meanwhile save the model of record) nor published; restoreModel() brings the
    // model of record back.
    void scoreWithModel(model::ReflectanceModel m);
    void restoreModel();

    // Sample propagation for the next fits (docs/method.md "Propagation"); saved in the project.
    Status setPropagation(const model::PropagationSettings& settings);
    // What propagation did in the last fit or ingest.
    const PropagationReport& propagationReport() const { return m_propagationReport; }

    // Colour calibration (docs/method.md "Colour calibration"). calibrateColor measures the chart, fits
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
    // current on the calling thread, the worker, whenever the session is called). With
    // options.resident, every model snapshot of a polynomial fit also holds its coefficients on
    // the GPU (ModelSnapshot::gpu), for a viewer's context of the same share group. Without it: the CPU. A photo the GPU cannot take (beyond
    // its storage-block limit) is projected on the CPU, with a notice.
    Status useGpu(gpu::Context& context, const fit::GpuFitOptions& options = {});
    // The fitted model relit from a camera (render/relight_renderer.h), on the GPU when one is in
    // use (falling back to the CPU, with a notice, if the GPU render fails).
    render::RenderResult renderRelit(const fit::FitResult& fit, const model::Camera& camera, const Eigen::Vector3d& light,
                                     const render::RenderOptions& options, const Job& job = Job::quiet()) const;
    // Incremental: project one photo, add it to the moments and refit, O(vertices). `decoded`:
    // the photo already decoded (io::loadLinearImage of its file), saving a second decode.
    Expected<fit::FitResult> ingest(int photoId, const Job& job = Job::quiet(), const cv::Mat* decoded = nullptr);

    // Tethered capture (lib/capture). A file already complete inside the project folder (staged:
    // downloaded, its size checked, fsynced) becomes the view's next fit photo, journalled as
    // "photo capture", before it is even decoded: whatever happens next, the shot is in the
    // project. The staged file is linked into photos/ and then removed; on failure it stays
    // where it was. The photo waits for its light (captureLight).
    Expected<int> registerCapture(int view, const std::filesystem::path& staged, const std::string& originalName);
    // The light of one photo from its view's spheres, finding them on this photo when the view has
    // none yet. The decoded photo is kept in `decoded` (for ingest). A photo that cannot be read,
    // or whose size differs from the view's camera, is marked failed with the reason, and the
    // error returned.
    Expected<LightDetection> captureLight(int photoId, io::LinearImage* decoded = nullptr, const Job& job = Job::quiet());

    // The next light for the view (docs/method.md "Next light"); brings the samples up to date first and
    // changes nothing in the project.
    Expected<SuggestReport> suggestLight(int view, const SuggestRequest& request, const Job& job = Job::quiet());

    // Coverage of one view by all samples so far (every view's photos count).
    // With `image`, also writes the view's coverage image there (PNG, render/coverage_image.h).
    ViewCoverage coverage(int view, const fit::FitResult& fit, const Job& job = Job::quiet(),
                          const std::filesystem::path* image = nullptr) const;
    // Each vertex's largest angular gap for the view, degrees (fit/coverage.h); NaN where the
    // vertex faces away from the view's camera. A viewer's "coverage gap" display.
    std::vector<float> vertexGapsDeg(int view, const Job& job = Job::quiet()) const;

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
    Session();
    // One change to the project (see "Changes"): `after` is the whole new project.
    struct Change {
        std::string command;                  // the journal's name ("photo remove")
        std::string summary;                  // one line for history
        nlohmann::json args = nlohmann::json::object();
        std::vector<std::string> added;       // files the command copied in (removed on failure)
        std::vector<std::string> removed;     // files to move to the trash
        std::vector<Event> events;            // published once it is committed
        bool derived = false;                 // state the pipeline learnt, not a user's command
    };
    Status commit(model::Project after, Change change);
    // inOneEntry's state while its body runs: commits save the manifest and move files but
    // journal nothing; the batch's entry is appended at its end.
    struct Batch {
        io::JournalEntry entry;   // seq, names, the record of the project before
        std::string beforeText;   // project.json's bytes before the batch
        model::Project before;
        std::vector<Event> events;
        io::PendingChange pending;  // its record for a crash (io/journal.h), grown by each change
        int commits = 0;          // a batch of one change keeps that change's names
        std::string innerCommand, innerSummary;
        nlohmann::json innerArgs;
    };
    std::optional<Batch> m_batch;
    Status commitInBatch(model::Project after, Change change);
    // The project just saved becomes the live one; while scoring (scoreWithModel) it keeps the
    // model being scored.
    void adoptSaved(model::Project saved);
    // Takes back everything a batch did (files, manifest, the live project).
    void rollBackBatch(const Batch& batch);
    // The journal entry's number for the next change.
    std::int64_t nextSeq() const { return m_journal.empty() ? 1 : m_journal.back().seq + 1; }
    // A new model snapshot from a fit that started at `started`, and its event.
    void publishModel(const fit::FitResult& r, std::chrono::steady_clock::time_point started);
    // Takes back the change of journal entry `reverts` (undo and redo of command `target`).
    Expected<io::JournalEntry> revertBy(std::int64_t reverts, io::JournalKind kind, std::int64_t target);
    Expected<io::JournalEntry> revert(const io::JournalEntry& entry, io::JournalKind kind, const io::JournalEntry& target);
    // detectLights on the view's spheres (there are some).
    Expected<std::vector<LightDetection>> detectLightsOnSpheres(int view, bool all, const Job& job);
    // Removes what a failed change had begun to record (its history file and trash folder).
    void removeRecord(std::int64_t seq) const;
    // After a whole-project change (undo, redo, removals): forgets every derived in-memory state.
    void resetDerivedState();
    void publish(const Event& e) const;
    void notify(Severity severity, std::string text, ErrorSubject subject = {}) const;
    // The job with its progress also published as Progress events.
    Job withProgressEvents(const Job& job) const;
    std::optional<model::Settings> m_modelOfRecord;  // while scoring with another model
    std::vector<io::JournalEntry> m_journal;  // writing sessions: read at open, appended by commit
    std::shared_ptr<Snapshots> m_snapshots;
    std::vector<std::pair<int, EventHandler>> m_handlers;
    int m_nextHandler = 1;
    // Forgets the in-memory samples of a view's photos (its camera or colours changed).
    void dropSamplesOfView(int view);
    std::uint64_t cacheKey(const model::Photo& p) const;
    std::filesystem::path cachePath(const model::Photo& p) const;
    // Projects one photo (or loads it from the cache); sets *fromCache, and *onGpu when given.
    Expected<samples::PhotoSamples> samplesFor(const model::Photo& p, const Job& job, bool* fromCache,
                                               bool* onGpu = nullptr, const cv::Mat* decoded = nullptr);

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
    std::shared_ptr<GpuGraveyard> m_graveyard;  // the GPU models snapshots let go of (useGpu)
    ComputeEngine m_engine;  // the CPU, or the GPU stages after useGpu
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
// "3, 4, 7": photo ids for messages and summaries.
std::string photoIdList(const std::vector<int>& ids);

}  // namespace relume::pipeline
