#include "pipeline/session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <sstream>
#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"
#include "io/camera_json.h"
#include "io/file_digest.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "calib/sphere_outline.h"
#include "pipeline/light_detection.h"
#include "io/project_file.h"
#include "model/light.h"
#include "fit/basis_fitter.h"
#include "fit/coverage.h"
#include "raster/views.h"
#include "render/coverage_image.h"
#include "samples/propagation.h"
#include "samples/sample_cache.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

// Bump when the projection changes what it keeps, so that old caches are rebuilt.
constexpr std::uint64_t kProjectionVersion = 4;

std::uint64_t meshFingerprint(const model::Mesh& m) {
    std::uint64_t h = samples::fingerprint(m.positions.data(), m.positions.size() * sizeof(model::Vec3f));
    h = samples::fingerprint(m.normals.data(), m.normals.size() * sizeof(model::Vec3f), h);
    return samples::fingerprint(m.triangles.data(), m.triangles.size() * sizeof(model::Triangle), h);
}

bool isNumber(const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

bool isFitCandidate(const model::Photo& p) {
    return p.role == model::PhotoRole::Fit && model::hasUsableLight(p) && p.status != model::PhotoStatus::Failed;
}

Expected<Session> Session::create(const fs::path& folder, const fs::path& meshFile,
                                  const model::Settings& settings, const OpenOptions& options) {
    std::error_code ec;
    if (fs::exists(folder, ec) && !(fs::is_directory(folder, ec) && fs::is_empty(folder, ec)))
        return fail(ErrorCode::AlreadyExists, folder.string() + " already exists; choose a new project name or remove it",
                    {-1, "", folder.string()});
    auto loaded = io::loadMesh(meshFile);
    if (!loaded) return std::unexpected(loaded.error());
    const bool created = !fs::exists(folder, ec);
    fs::create_directories(folder, ec);
    if (ec) return fail(folder.string() + ": cannot create the project folder (" + ec.message() + ")");
    Session s;
    s.m_folder = folder;
    // Held from here: a second `new` of the same folder waits, then finds the first's project.
    // Without the lock, another process is making this project: its folder is left to it.
    auto lock = io::ProjectLock::acquire(folder, options.command, options.waitSeconds);
    if (!lock) return std::unexpected(lock.error());
    s.m_lock.emplace(std::move(*lock));
    if (fs::exists(folder / io::kManifestName, ec))
        return fail(folder.string() + " already exists; choose a new project name or remove it");
    fs::create_directories(folder / "mesh", ec);
    s.m_project.name = folder.stem().string();
    s.m_project.meshFile = "mesh/" + meshFile.filename().string();
    s.m_project.meshOriginalName = meshFile.filename().string();
    s.m_project.settings = settings;
    s.m_mesh = std::move(loaded->mesh);
    s.m_meshReport = loaded->report;
    s.m_meshFingerprint = meshFingerprint(s.m_mesh);
    s.m_store = samples::SampleStore(s.m_mesh.vertexCount());
    s.updateBasisFrame();
    Status st = io::copyFileAtomic(meshFile, folder / s.m_project.meshFile);
    if (st) st = io::saveProject(folder, s.m_project);
    if (!st) {  // as it was: no folder, or the empty one it was given
        if (created) {
            fs::remove_all(folder, ec);
        } else {
            fs::remove_all(folder / "mesh", ec);
            fs::remove(folder / io::kLockName, ec);
        }
        return std::unexpected(st.error());
    }
    if (options.events) s.subscribe(options.events);
    s.m_snapshots->publishProject(s.m_project);
    return s;
}

Expected<Session> Session::open(const fs::path& folder, const OpenOptions& options) {
    std::optional<io::ProjectLock> lock;
    if (options.write) {
        std::error_code ec;
        if (!fs::is_regular_file(folder / io::kManifestName, ec))  // no lock file in what is no project
            return std::unexpected(io::loadProject(folder).error());
        auto taken = io::ProjectLock::acquire(folder, options.command, options.waitSeconds);
        if (!taken) return std::unexpected(taken.error());
        lock.emplace(std::move(*taken));
    }
    std::vector<io::JournalEntry> journal;
    std::string recovered;
    if (options.write) {  // a writer appends to it: one from a newer Relume is refused
        auto read = io::readJournal(folder);
        if (!read) return std::unexpected(read.error());
        journal = std::move(*read);
        auto said = recoverInterruptedChange(folder, journal);
        if (!said) return std::unexpected(said.error());
        recovered = std::move(*said);
    }
    // Read with the lock held: the latest manifest.
    auto project = io::loadProject(folder, !options.write && options.readNewerSchema);
    if (!project) return std::unexpected(project.error());
    auto loaded = io::loadMesh(folder / project->meshFile);
    if (!loaded) return failWithContext(loaded.error(), "the project's mesh cannot be read: ");
    Session s;
    s.m_folder = folder;
    s.m_lock = std::move(lock);
    s.m_journal = std::move(journal);
    s.m_project = std::move(*project);
    s.m_mesh = std::move(loaded->mesh);
    s.m_meshReport = loaded->report;
    s.m_meshFingerprint = meshFingerprint(s.m_mesh);
    s.m_store = samples::SampleStore(s.m_mesh.vertexCount());
    s.updateBasisFrame();
    if (options.events) s.subscribe(options.events);
    if (!recovered.empty()) s.notify(Severity::Warning, folder.string() + ": " + recovered, {-1, "", folder.string()});
    if (s.m_lock)
        if (const auto& gone = s.m_lock->tookOverFrom())
            s.notify(Severity::Warning, folder.string() + ": \"" + gone->command + "\" (pid " + std::to_string(gone->pid) +
                                            ") ended without finishing; its lock was taken over (what it had not saved is not in the project)",
                     {-1, "", folder.string()});
    if (s.m_project.schemaVersion > model::Project::kSchemaVersion)
        s.notify(Severity::Warning, folder.string() + " was written by a newer Relume (schema " +
                                        std::to_string(s.m_project.schemaVersion) + "; this version knows up to " +
                                        std::to_string(model::Project::kSchemaVersion) +
                                        "): opened read-only, with what this version knows of it; update Relume to change it",
                 {-1, "", folder.string()});
    s.m_snapshots->publishProject(s.m_project);
    return s;
}

void Session::updateBasisFrame() {
    std::vector<model::Vec3f> frame;
    if (m_project.settings.frame == model::BasisFrame::View && !m_project.views.empty()) {
        // Towards the camera: −(the optical axis) in the world, Rᵀ (0, 0, −1).
        const Eigen::Vector3f axis = (m_project.views.front().camera.R.transpose() * Eigen::Vector3d(0, 0, -1)).cast<float>();
        frame.assign(m_mesh.vertexCount(), axis.normalized());
    }
    if (frame != m_mesh.frameNormals) m_momentsValid = false;
    m_mesh.frameNormals = std::move(frame);
}

Status Session::checkOutput(const fs::path& output, const std::string& option, const fs::path& allowed) const {
    return io::checkOutputPath(m_folder, output, option, allowed);
}

Expected<int> Session::resolveView(const std::string& v) const {
    const auto& views = m_project.views;
    if (views.empty()) return fail(ErrorCode::NotFound, "the project has no view yet; add one first");
    for (std::size_t i = 0; i < views.size(); ++i)
        if (views[i].name == v) return static_cast<int>(i);
    if (isNumber(v)) {
        const long i = std::stol(v);
        if (i >= 0 && static_cast<std::size_t>(i) < views.size()) return static_cast<int>(i);
    }
    std::string names;
    for (std::size_t i = 0; i < views.size(); ++i)
        names += (i ? ", " : "") + std::to_string(i) + " \"" + views[i].name + "\"";
    return fail("no view \"" + v + "\" (the project has: " + names + ")");
}

Expected<int> Session::addView(const model::Camera& camera, std::string name) {
    if (name.empty()) name = "view" + std::to_string(m_project.views.size());
    if (auto problem = model::viewNameProblem(name)) return fail(*problem + ": \"" + name + "\"");
    for (const auto& v : m_project.views)
        if (v.name == name) return fail("a view named \"" + name + "\" already exists");
    model::Project after = m_project;
    after.views.push_back({name, camera});
    const int index = static_cast<int>(after.views.size() - 1);
    Change change{"view add", "added view \"" + name + "\"", {{"view", name}}};
    change.events.push_back(ViewAdded{index, name});
    if (auto st = commit(std::move(after), std::move(change)); !st) return std::unexpected(st.error());
    updateBasisFrame();
    return index;
}

Status Session::setCamera(int view, const model::Camera& camera, std::string source) {
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size())
        return fail("no view " + std::to_string(view));
    model::View& v = m_project.views[view];
    if (camera.width != v.camera.width || camera.height != v.camera.height)
        return fail("the camera is for " + std::to_string(camera.width) + "×" + std::to_string(camera.height) +
                    " images, but view \"" + v.name + "\" has " + std::to_string(v.camera.width) + "×" +
                    std::to_string(v.camera.height) + " photos; give the camera of these photos");
    if (!(camera.fx > 0 && camera.fy > 0) || !camera.R.allFinite() || !camera.t.allFinite())
        return fail("the camera is not valid (focal must be positive, pose finite)");
    model::Project after = m_project;
    model::View& w = after.views[view];
    w.camera = camera;
    w.cameraSource = source;
    // The photos' lights stay in the view's frame, so their world directions turn with the pose.
    // A sphere light also depends on the intrinsics (the ray through its highlight): computed
    // again from the highlights found, with the new ones.
    for (auto& p : after.photos)
        if (p.view == view && p.lightSource == model::LightSource::Sphere)
            if (auto lp = lightFromHighlights(p.highlights, w.spheres, w.camera)) p.lightLp = *lp;
    Change change{"view camera", "view \"" + v.name + "\": camera " + source, {{"view", v.name}, {"source", source}}};
    change.events.push_back(ViewChanged{view, "camera"});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    dropSamplesOfView(view);
    updateBasisFrame();
    return {};
}

void Session::dropSamplesOfView(int view) {
    for (const auto& p : m_project.photos)
        if (p.view == view && m_store.remove(p.id)) m_momentsValid = false;
    if (static_cast<std::size_t>(view) < m_seen.size()) m_seen[view].clear();
}

Expected<AddPhotosResult> Session::addPhotos(int view, const std::vector<fs::path>& files,
                                             const LightSource& lights, model::PhotoRole role,
                                             const Job& outer) {
    const Job job = withProgressEvents(outer);
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size())
        return fail("no view " + std::to_string(view));
    if (files.empty()) return fail("no photo given");
    if (lights.fixed && lights.lpFile) return fail(ErrorCode::InvalidArgument, "give either one light for every photo or an .lp file, not both");
    const model::Camera& camera = m_project.views[view].camera;
    AddPhotosResult result;
    std::optional<io::LpFile> lp;
    if (lights.lpFile) {
        auto read = io::readLp(*lights.lpFile);
        if (!read) return std::unexpected(read.error());
        lp = std::move(*read);
        for (const auto& n : lp->notes) result.notes.push_back(lights.lpFile->filename().string() + ": " + n);
    }
    std::optional<Eigen::Vector3d> fixedLp;
    if (lights.fixed) {
        auto d = model::normalizedDirection(*lights.fixed);
        if (!d) return fail(ErrorCode::InvalidArgument, "the light given: " + d.error().message);
        fixedLp = *d;
    }
    const bool fromSphere = !lights.fixed && !lights.lpFile;
    std::vector<model::SphereOutline> spheres = m_project.views[view].spheres;

    // Check everything before copying anything.
    std::vector<model::Photo> added;
    int nextId = m_project.nextPhotoId;
    for (std::size_t i = 0; i < files.size(); ++i) {
        job.checkCancelled();
        const fs::path& f = files[i];
        auto image = io::loadLinearImage(f);  // decoded once: checked here, and the sphere read from it
        if (!image) return std::unexpected(image.error());
        const cv::Size size = image->rgb.size();
        if (size.width != camera.width || size.height != camera.height)
            return fail(f.string() + ": the photo is " + std::to_string(size.width) + "×" +
                        std::to_string(size.height) + " but view \"" + m_project.views[view].name +
                        "\" has a " + std::to_string(camera.width) + "×" + std::to_string(camera.height) +
                        " camera; add it to a view with a matching camera");
        auto digest = io::digestFile(f);  // the file as given, for `relume check`
        if (!digest) return std::unexpected(digest.error());
        model::Photo p;
        p.id = nextId++;
        p.originalName = f.filename().string();
        p.bytes = digest->bytes;
        p.sha256 = digest->sha256;
        char prefix[16];
        std::snprintf(prefix, sizeof prefix, "%04d_", p.id);
        p.file = "photos/" + std::string(prefix) + p.originalName;
        p.view = view;
        p.role = role;
        if (fixedLp) {
            p.lightLp = fixedLp;
            p.lightSource = model::LightSource::Manual;
        }
        if (lp) {
            const io::LpEntry* e = lp->find(p.originalName);
            if (!e)
                return fail(f.string() + ": not listed in " + lights.lpFile->string() +
                            " (each photo needs a line `" + p.originalName + " x y z`)");
            p.lightLp = e->light;
            p.lightSource = model::LightSource::LpFile;
        }
        if (fromSphere) {
            if (spheres.empty()) {
                // The view's first photo: find its spheres, which then stay fixed for the view.
                auto found = calib::detectSpheres(image->rgb);
                if (found) {
                    spheres = mirrorBallsAmong(*found, image->rgb);
                    if (spheres.empty()) found = fail("no chrome sphere found (only round objects that light up broadly)");
                }
                if (!found && i == 0)
                    result.notes.push_back("no light given and " + found.error().message +
                                           ": the photos wait for a light (from a sphere outline given by hand, a light per photo, or an .lp file)");
            }
            if (!spheres.empty()) applyDetection(p, detectLight(image->rgb, spheres, camera));
        }
        added.push_back(p);
        job.report(0.8 * (i + 1) / files.size(), "checking photos");
    }

    if (!writable())  // before copying anything
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to change it");
    std::error_code ec;
    const fs::path photoFolder = m_folder / "photos";
    const bool madeFolder = !fs::exists(photoFolder, ec);
    if (madeFolder) {
        fs::create_directories(photoFolder, ec);
        if (ec) return fail(ErrorCode::WriteFailed, photoFolder.string() + ": cannot create the folder (" + ec.message() + ")");
    }
    Change change;
    const auto undoCopies = [&] {
        for (const auto& f : change.added) fs::remove(m_folder / f, ec);
        if (madeFolder) fs::remove(photoFolder, ec);  // only when empty again
    };
    for (std::size_t i = 0; i < added.size(); ++i) {
        if (auto st = io::copyFileAtomic(files[i], m_folder / added[i].file); !st) {
            undoCopies();
            return std::unexpected(st.error());
        }
        change.added.push_back(added[i].file);
    }
    model::Project after = m_project;
    after.views[view].spheres = spheres;
    std::vector<std::string> originals;
    for (auto& p : added) {
        after.photos.push_back(p);
        result.ids.push_back(p.id);
        originals.push_back(p.originalName);
        if (p.lightLp || p.lightStatus != model::LightStatus::Ok)
            change.events.push_back(LightChanged{p.id, p.lightSource, p.lightStatus, p.lightLp, p.lightConfidence});
    }
    after.nextPhotoId = nextId;
    change.events.insert(change.events.begin(), PhotosAdded{view, result.ids});
    change.command = "photo add";
    change.summary = "added " + std::to_string(added.size()) + " " + model::roleName(role) + " photo(s) to view \"" +
                     m_project.views[view].name + "\"";
    change.args = {{"view", m_project.views[view].name}, {"photos", result.ids}, {"files", originals},
                   {"role", model::roleName(role)}};
    if (auto st = commit(std::move(after), change); !st) {
        if (madeFolder) fs::remove(photoFolder, ec);
        return std::unexpected(st.error());
    }
    job.report(1.0, "photos added");
    return result;
}

Status Session::setModel(model::ReflectanceModel m, std::optional<model::FitDomain> domain,
                         std::optional<model::ModelSelection> selection) {
    const model::FitDomain d = domain.value_or(m_project.settings.domain);
    if (m_project.settings.model == m && m_project.settings.domain == d && !selection &&
        !m_project.settings.selection)
        return {};
    const model::Settings before = m_project.settings;
    // Shadow-fitting models keep other samples (samples/projection.h): the photos are re-projected.
    const bool resample = model::modelInfo(m).fitsShadows != model::modelInfo(before.model).fitsShadows;
    model::Project after = m_project;
    after.settings.model = m;
    after.settings.domain = d;
    after.settings.selection = std::move(selection);
    const std::string modelText(model::modelName(m)), domainText(model::domainName(d));
    Change change{"model", "model " + modelText + " (" + domainText + ")", {{"model", modelText}, {"domain", domainText}}};
    change.events.push_back(SettingsChanged{});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    if (resample) {
        m_store = samples::SampleStore(m_mesh.vertexCount());
        m_momentsValid = false;
    }
    return {};
}

void Session::scoreWithModel(model::ReflectanceModel m) {
    if (!m_modelOfRecord) m_modelOfRecord = m_project.settings;
    const bool resample = model::modelInfo(m).fitsShadows != model::modelInfo(m_project.settings.model).fitsShadows;
    m_project.settings.model = m;
    if (resample) {
        m_store = samples::SampleStore(m_mesh.vertexCount());
        m_momentsValid = false;
    }
}

void Session::restoreModel() {
    if (!m_modelOfRecord) return;
    const model::Settings record = std::move(*m_modelOfRecord);
    m_modelOfRecord.reset();
    scoreWithModel(record.model);
    m_modelOfRecord.reset();
    m_project.settings = record;
}

samples::ProjectionOptions Session::projectionOptions(int view) const {
    samples::ProjectionOptions o;
    o.saturation = m_project.settings.saturation;
    o.depthMapSize = m_project.settings.depthMapSize;
    o.keepShadowed = model::modelInfo(m_project.settings.model).fitsShadows;
    const auto& v = m_project.views.at(view);
    if (!v.spheres.empty()) {
        o.mask = cv::Mat(v.camera.height, v.camera.width, CV_8U, cv::Scalar(0));
        // The sphere and a margin for its blurred rim and reflections of the object in it.
        for (const auto& sphere : v.spheres) calib::drawOutlineMask(o.mask, sphere, 3.0 + 0.05 * sphere.radius);
    }
    if (v.color) {
        o.color = *v.color;
        o.rangeExponent = samples::rangeExponentFor(*v.color, o.saturation);
        if (v.color->maskChart) {
            if (o.mask.empty()) o.mask = cv::Mat(v.camera.height, v.camera.width, CV_8U, cv::Scalar(0));
            std::vector<cv::Point> chart;
            for (const auto& c : v.color->chartCorners)
                chart.emplace_back(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
            cv::fillConvexPoly(o.mask, chart, cv::Scalar(255));
        }
    }
    return o;
}

std::uint64_t Session::cacheKey(const model::Photo& p) const {
    std::ostringstream key;
    key.precision(17);
    const Eigen::Vector3d light = *model::worldLight(m_project, p);
    key << kProjectionVersion << '|' << m_meshFingerprint << '|' << p.file << '|'
        << io::cameraToJson(m_project.views[p.view].camera).dump() << '|' << light.x() << ','
        << light.y() << ',' << light.z() << '|' << m_project.settings.saturation << '|'
        << m_project.settings.depthMapSize << '|' << model::modelInfo(m_project.settings.model).fitsShadows;
    for (const auto& sphere : m_project.views[p.view].spheres) key << '|' << io::sphereToJson(sphere).dump();
    if (const auto& color = m_project.views[p.view].color) key << '|' << io::colorCorrectionToJson(*color).dump();
    std::error_code ec;
    key << '|' << fs::file_size(photoPath(p), ec) << '|' << p.sha256;  // the bytes imported, where recorded
    const std::string s = key.str();
    return samples::fingerprint(s.data(), s.size());
}

fs::path Session::cachePath(const model::Photo& p) const {
    return io::cacheFolder(m_folder) / "samples" / ("photo_" + std::to_string(p.id) + ".bin");
}

Expected<samples::PhotoSamples> Session::samplesFor(const model::Photo& p, const Job& job,
                                                    bool* fromCache, bool* onGpu, const cv::Mat* decoded) {
    if (onGpu) *onGpu = false;
    const std::uint64_t key = cacheKey(p);
    samples::ProjectionStats counts;
    if (auto cached = samples::readSampleCache(cachePath(p), key, m_mesh.vertexCount(), &counts)) {
        *fromCache = true;
        m_sampleCounts[p.id] = counts;
        return std::move(*cached);
    }
    *fromCache = false;
    Expected<io::LinearImage> image = decoded ? io::LinearImage{*decoded, 16} : io::loadLinearImage(photoPath(p));
    if (!image) return std::unexpected(image.error());
    const auto& camera = m_project.views[p.view].camera;
    const Eigen::Vector3d light = *model::worldLight(m_project, p);
    const auto notice = [&](const std::string& text) {
        notify(Severity::Warning, photoPath(p).string() + ": " + text, {p.id, "", photoPath(p).string()});
    };
    auto projected = m_engine.project(m_mesh, camera, light, image->rgb, p.id, projectionOptions(p.view), job, &counts,
                                      onGpu, notice);
    if (!projected) return failWithContext(projected.error(), photoPath(p).string() + ": ");
    m_sampleCounts[p.id] = counts;
    if (auto st = samples::writeSampleCache(cachePath(p), *projected, key, counts); !st)
        notify(Severity::Warning, "the sample cache could not be written (" + st.error().message +
                     "); results are correct but will be recomputed next time");
    return projected;
}

Status Session::requireAligned(int view) const {
    if (viewAligned(view)) return {};
    const std::string& name = m_project.views.at(view).name;
    return fail(ErrorCode::NotAligned,
                "view \"" + name + "\" is not aligned yet: its camera's pose is a placeholder made from a photo; place it "
                "with picked point pairs (or import its camera)",
                {-1, name, m_folder.string()});
}

std::string Session::unalignedNote(int view, std::size_t count, std::string_view role) const {
    return requireAligned(view).error().message + "; its " + std::to_string(count) + " " + std::string(role) +
           " photo(s) are left out until then";
}

Expected<FitSummary> Session::updateSamples(const Job& job) {
    FitSummary summary;
    const auto feeds = [&](const model::Photo& p) { return isFitCandidate(p) && viewAligned(p.view); };
    // Drop samples of photos that are no longer fit photos.
    std::vector<int> stale;
    for (const auto& ps : m_store.photos()) {
        const model::Photo* p = m_project.findPhoto(ps.photoId());
        if (!p || !feeds(*p)) stale.push_back(ps.photoId());
    }
    for (int id : stale) m_store.remove(id);
    if (!stale.empty()) m_momentsValid = false;

    std::vector<std::size_t> todo;
    std::vector<std::size_t> unaligned(m_project.views.size(), 0);
    for (std::size_t i = 0; i < m_project.photos.size(); ++i) {
        const model::Photo& p = m_project.photos[i];
        if (feeds(p)) todo.push_back(i);
        else if (isFitCandidate(p)) ++unaligned[p.view];
    }
    for (std::size_t v = 0; v < unaligned.size(); ++v) {
        if (!unaligned[v]) continue;
        summary.photosUnaligned += unaligned[v];
        summary.notes.push_back(unalignedNote(static_cast<int>(v), unaligned[v], "fit"));
    }
    // What the projection learns of the photos (projected, or failed and why) is committed at the
    // end, as derived state: a cancelled update leaves the project as it was.
    model::Project learnt = m_project;
    Change change{"photo status", "", {}};
    change.derived = true;
    const auto statusChanged = [&](const model::Photo& p) {
        change.events.push_back(PhotoStatusChanged{p.id, p.status, p.message});
    };
    for (std::size_t k = 0; k < todo.size(); ++k) {
        job.checkCancelled();
        model::Photo& p = learnt.photos[todo[k]];
        const std::string stage = "projecting photo " + std::to_string(k + 1) + "/" + std::to_string(todo.size());
        const Job sub([&](double f, const std::string&) { job.report((k + f) / todo.size(), stage); },
                      nullptr, job.threads());
        job.report(static_cast<double>(k) / todo.size(), stage);
        if (m_store.find(p.id)) {
            ++summary.photosFromCache;
            continue;
        }
        bool fromCache = false, onGpu = false;
        auto s = samplesFor(p, sub, &fromCache, &onGpu);
        if (!s) {
            p.status = model::PhotoStatus::Failed;
            p.message = s.error().message;
            statusChanged(p);
            ++summary.photosFailed;
            notify(Severity::Warning, "photo " + std::to_string(p.id) + " skipped: " + p.message, {p.id, "", photoPath(p).string()});
            continue;
        }
        ++(fromCache ? summary.photosFromCache : summary.photosProjected);
        summary.photosProjectedGpu += onGpu;
        if (p.status != model::PhotoStatus::Projected) {
            p.status = model::PhotoStatus::Projected;
            p.message.clear();
            statusChanged(p);
        }
        m_store.add(std::move(*s));
        m_momentsValid = false;
    }
    if (!change.events.empty()) {
        change.summary = std::to_string(change.events.size()) + " photo state(s) learnt by the projection";
        if (!writable()) {  // a reader keeps what it learnt to itself
            m_project = std::move(learnt);
            m_snapshots->publishProject(m_project);
            for (const auto& e : change.events) publish(e);
        } else if (auto st = commit(learnt, std::move(change)); !st) {
            notify(Severity::Warning, "the photo states could not be saved: " + st.error().message);
            m_project = std::move(learnt);
        }
    }
    publish(SamplesUpdated{m_store.photos().size(), m_store.keptCount()});
    summary.photosUsed = m_store.photos().size();
    for (const auto& p : m_project.photos)
        if (m_store.find(p.id)) summary.sampleCounts.push_back({p.id, m_sampleCounts[p.id]});
    summary.samples = m_store.keptCount();
    summary.sampleStoreBytes = m_store.memoryBytes();
    job.report(1.0, "samples up to date");
    return summary;
}

Expected<fit::FitResult> Session::fit(const Job& outer, FitSummary* summary,
                                      const fit::FitOptions& options) {
    const Job job = withProgressEvents(outer);
    const auto started = std::chrono::steady_clock::now();
    auto s = updateSamples(job);
    if (!s) return std::unexpected(s.error());
    if (s->photosUsed == 0 && s->photosUnaligned > 0) {  // a model of nothing would look like a result
        std::string all;
        for (const auto& n : s->notes) all += (all.empty() ? "" : "; ") + n;
        ErrorSubject first;
        for (std::size_t v = 0; v < m_project.views.size() && first.view.empty(); ++v)
            if (!viewAligned(static_cast<int>(v))) first = requireAligned(static_cast<int>(v)).error().subject;
        return fail(ErrorCode::NotAligned, "no fit photo can be used: " + all, first);
    }
    if (auto st = refreshMoments(job); !st) return std::unexpected(st.error());
    withdrawBorrowed(job.threads());
    job.report(0.0, "fitting");
    auto fitted = fitMoments(options, job);
    if (!fitted) return std::unexpected(fitted.error());
    m_propagationReport = {};
    if (m_project.settings.propagation.enabled) {
        // The fit without the borrowed samples first, for the report of what propagation adds.
        const std::size_t without = fitted->count(fit::VertexState::Fitted);
        lendSamples(job);
        if (m_borrowedIn) {
            fitted = fitMoments(options, job);
            if (!fitted) return std::unexpected(fitted.error());
        }
        m_propagationReport.fittedWithout = without;
        m_propagationReport.fittedWith = fitted->count(fit::VertexState::Fitted);
    }
    fit::FitResult r = std::move(*fitted);
    s->propagation = m_propagationReport;
    s->device = m_engine.deviceName();
    s->fitted = r.count(fit::VertexState::Fitted);
    s->underDetermined = r.count(fit::VertexState::UnderDetermined);
    s->unobserved = r.count(fit::VertexState::Unobserved);
    if (summary) *summary = *s;
    publishModel(r, started);
    job.report(1.0, "fitting");
    return r;
}

Expected<fit::FitResult> Session::ingest(int photoId, const Job& outer, const cv::Mat* decoded) {
    const Job job = withProgressEvents(outer);
    const auto started = std::chrono::steady_clock::now();
    const model::Photo* p = m_project.findPhoto(photoId);
    if (!p) return fail("no photo " + std::to_string(photoId));
    if (!p->lightLp) return fail("photo " + std::to_string(photoId) + " has no light yet");
    if (auto st = requireAligned(p->view); !st) return std::unexpected(st.error());
    if (p->role != model::PhotoRole::Fit)
        return fail("photo " + std::to_string(photoId) + " is a " + model::roleName(p->role) +
                    " photo; only fit photos enter the fit");
    if (auto st = refreshMoments(job); !st) return std::unexpected(st.error());
    bool fromCache = false;
    auto s = samplesFor(*p, job, &fromCache, nullptr, decoded);
    if (!s) return std::unexpected(s.error());
    withdrawBorrowed(job.threads());  // before the store changes: the loans point into its photos
    replacePhotoSums(m_store.find(photoId), *s, job);
    m_store.add(std::move(*s));
    if (!m_momentsValid)  // the GPU failed to add them: the CPU rebuilds them
        if (auto st = refreshMoments(job, true); !st) return std::unexpected(st.error());
    m_propagationReport = {};
    if (m_project.settings.propagation.enabled) lendSamples(job);
    auto fitted = fitMoments({}, job);
    if (fitted) publishModel(*fitted, started);
    return fitted;
}

void Session::publishModel(const fit::FitResult& r, std::chrono::steady_clock::time_point started) {
    std::shared_ptr<const GpuModel> onGpu;
    if (m_graveyard) m_graveyard->collect();  // what earlier snapshots' holders let go of
    if (m_engine.gpu() && usesMoments() && m_engine.gpuOptions().resident) {
        if (auto copy = copyResidentFit(m_engine.residentFit(), r.vertexCount()))
            onGpu = GpuGraveyard::share(m_graveyard, std::move(*copy));
        else
            notify(Severity::Warning, "the model is not shared on the GPU (" + copy.error().message +
                                          "); a viewer draws it from the CPU's coefficients");
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const std::uint64_t version = m_snapshots->publishModel(r, seconds, std::move(onGpu));
    publish(ModelRefitted{version, seconds, r.count(fit::VertexState::Fitted), r.count(fit::VertexState::UnderDetermined),
                          r.count(fit::VertexState::Unobserved)});
}

void Session::replacePhotoSums(const samples::PhotoSamples* old, const samples::PhotoSamples& fresh, const Job& job) {
    const auto notice = [&](const std::string& text) { notify(Severity::Warning, text, {fresh.photoId()}); };
    // Invalid while the chunks go through: a failure or a cancellation half way leaves sums that
    // only a rebuild can mend.
    m_momentsValid = false;
    bool ok = true;
    if (usesMoments()) {
        if (old) ok = m_engine.add(m_mesh, *old, -1.0, m_moments, job, notice);
        if (ok) ok = m_engine.add(m_mesh, fresh, +1.0, m_moments, job, notice);
    } else {
        if (old) ok = m_engine.add(m_mesh, *old, -1.0, m_equations, job, notice);
        if (ok) ok = m_engine.add(m_mesh, fresh, +1.0, m_equations, job, notice);
    }
    m_momentsValid = ok;
}

render::RenderResult Session::renderRelit(const fit::FitResult& fit, const model::Camera& camera,
                                         const Eigen::Vector3d& light, const render::RenderOptions& options,
                                         const Job& job) const {
    return m_engine.render(m_mesh, fit, camera, light, options, job,
                           [&](const std::string& text) { notify(Severity::Warning, text); });
}

Status Session::setPropagation(const model::PropagationSettings& settings) {
    if (!(settings.minCoverage >= 0 && settings.minCoverage <= 1))
        return fail("the propagation's coverage threshold must lie in 0..1");
    if (!(settings.maxNormalAngleDeg > 0 && settings.maxNormalAngleDeg < 90))
        return fail("the propagation's normal angle must lie between 0 and 90 degrees");
    if (settings.maxIterations < 0) return fail("the propagation's iteration limit cannot be negative");
    model::Project after = m_project;
    after.settings.propagation = settings;
    Change change{"propagation", std::string("propagation ") + (settings.enabled ? "on" : "off"),
                  {{"enabled", settings.enabled}}};
    change.events.push_back(SettingsChanged{});
    return commit(std::move(after), std::move(change));
}

const std::vector<bool>& Session::seenBy(int view, int threads) {
    if (m_seen.size() < m_project.views.size()) m_seen.resize(m_project.views.size());
    auto& seen = m_seen[view];
    if (seen.empty())
        seen = raster::seenVertices(m_mesh, m_project.views[view].camera, m_project.settings.depthMapSize, threads);
    return seen;
}

void Session::withdrawBorrowed(int threads) {
    if (!m_borrowedIn) return;
    if (usesMoments()) m_moments.addBorrowed(m_mesh, m_store, m_propagation, -1.0, threads);
    else m_equations.addBorrowed(m_mesh, m_store, m_propagation, -1.0, threads);
    m_borrowedIn = false;
}

void Session::lendSamples(const Job& job) {
    withdrawBorrowed(job.threads());
    if (m_rings.offsets.size() != m_mesh.vertexCount() + 1) m_rings = model::vertexRings(m_mesh);
    std::vector<const std::vector<bool>*> sees;
    for (const auto& photo : m_store.photos()) {
        const model::Photo* p = m_project.findPhoto(photo.photoId());
        sees.push_back(&seenBy(p->view, job.threads()));
    }
    // The projection's N·L threshold; shadow-keeping models keep every light.
    const float minCosLight = model::modelInfo(m_project.settings.model).fitsShadows
                                  ? -2.0f
                                  : static_cast<float>(samples::ProjectionOptions{}.minCosLight);
    m_propagation =
        samples::propagateSamples(m_mesh, m_rings, m_store, sees, m_project.settings.propagation, minCosLight, job);
    if (usesMoments()) m_moments.addBorrowed(m_mesh, m_store, m_propagation, +1.0, job.threads());
    else m_equations.addBorrowed(m_mesh, m_store, m_propagation, +1.0, job.threads());
    m_borrowedIn = true;
    auto& r = m_propagationReport;
    r.enabled = true;
    r.receivers = m_propagation.receivers;
    r.samples = m_propagation.samples;
    r.iterations = m_propagation.iterations;
    r.converged = m_propagation.converged;
}

Status Session::useGpu(gpu::Context& context, const fit::GpuFitOptions& options) {
    auto engine = ComputeEngine::onGpu(context, options);
    if (!engine) return std::unexpected(engine.error());
    m_engine = std::move(*engine);
    m_graveyard = std::make_shared<GpuGraveyard>();
    return {};
}

bool Session::usesMoments() const {
    const auto m = m_project.settings.model;
    return model::isPolynomial(m) &&
           m_project.settings.domain == model::FitDomain::Linear;
}

Status Session::refreshMoments(const Job& job, bool onCpu) {
    const model::Settings& settings = m_project.settings;
    if (!usesMoments()) {
        if (m_momentsValid && m_equations.model() == settings.model && m_equations.domain() == settings.domain &&
            m_equations.vertexCount() == m_mesh.vertexCount() && !m_equations.basisOutgrown(m_store))
            return {};
        if (auto st = m_engine.build(settings.model, settings.domain, m_mesh, m_store, m_equations, job, onCpu); !st)
            return st;
        m_moments = samples::Moments();  // only one set of accumulators is held
        m_momentsValid = true;
        m_borrowedIn = false;
        return {};
    }
    if (m_momentsValid && m_moments.model() == settings.model && m_moments.vertexCount() == m_mesh.vertexCount())
        return {};
    m_equations = samples::NormalEquations();
    if (auto st = m_engine.build(settings.model, m_mesh, m_store, m_moments, job, onCpu); !st) return st;
    m_momentsValid = true;
    m_borrowedIn = false;
    return {};
}

Expected<fit::FitResult> Session::fitMoments(const fit::FitOptions& options, const Job& job) {
    job.report(0.0, "fitting");  // a stage of its own for progress bars (the fit itself reports nothing)
    fit::FitResult r;
    if (auto st = usesMoments() ? m_engine.fit(m_moments, options, r, job) : m_engine.fit(m_equations, options, r, job); !st)
        return std::unexpected(st.error());
    if (m_borrowedIn) {
        r.borrowed.assign(r.vertexCount(), 0);
        for (const auto& photo : m_propagation.borrowed)
            for (const auto& b : photo) r.borrowed[b.vertex] = static_cast<std::uint16_t>(std::min(65535, r.borrowed[b.vertex] + 1));
    }
    return r;
}

void judgeCoverage(ViewCoverage& c) {
    const double share = c.visible ? static_cast<double>(c.fitted) / static_cast<double>(c.visible) : 0.0;
    const bool fitted = share >= ViewCoverage::kEnoughFittedShare;
    const bool gaps = c.visible > 0 && c.p90GapDeg <= ViewCoverage::kEnoughGapDeg;
    c.enough = fitted && gaps;
    char text[200];
    if (c.visible == 0) std::snprintf(text, sizeof text, "not yet: no vertex of the mesh is visible from the view");
    else if (c.enough)
        std::snprintf(text, sizeof text, "enough: %.0f %% of the visible vertices fitted, 90 %% with a largest gap of %.0f° or less",
                      100 * share, c.p90GapDeg);
    else
        std::snprintf(text, sizeof text, "not yet: %.0f %% of the visible vertices fitted (%.0f %% needed), 90 %% with a gap of "
                      "%.0f° or less (%.0f° needed)", 100 * share, 100 * ViewCoverage::kEnoughFittedShare, c.p90GapDeg,
                      ViewCoverage::kEnoughGapDeg);
    c.verdict = text;
}

std::vector<float> Session::vertexGapsDeg(int view, const Job& job) const {
    const auto gaps = fit::computeCoverage(m_mesh, m_store, m_project.views.at(view).camera.center(), {}, job);
    std::vector<float> out(gaps.size());
    std::transform(gaps.begin(), gaps.end(), out.begin(), [](const fit::VertexCoverage& g) {
        return g.gap * static_cast<float>(180.0 / 3.14159265358979323846);  // NaN stays NaN
    });
    return out;
}

ViewCoverage Session::coverage(int view, const fit::FitResult& fit, const Job& job, const fs::path* image) const {
    const model::Camera& camera = m_project.views.at(view).camera;
    ViewCoverage c;
    c.view = m_project.views[view].name;
    if (!viewAligned(view)) {  // what it "sees" from a placeholder pose means nothing
        c.verdict = "not yet: " + requireAligned(view).error().message;
        return c;
    }
    const auto gaps = fit::computeCoverage(m_mesh, m_store, camera.center(), {}, job);
    const std::vector<bool> seen = raster::seenVertices(m_mesh, camera, m_project.settings.depthMapSize, job.threads());
    std::vector<float> visibleGaps;
    for (std::size_t v = 0; v < m_mesh.vertexCount(); ++v) {
        if (std::isnan(gaps[v].gap) || !seen[v]) continue;
        ++c.visible;
        c.fitted += fit.state[v] == fit::VertexState::Fitted;
        c.underDetermined += fit.state[v] == fit::VertexState::UnderDetermined;
        c.unobserved += fit.state[v] == fit::VertexState::Unobserved;
        visibleGaps.push_back(gaps[v].gap);
    }
    if (!visibleGaps.empty()) {
        std::sort(visibleGaps.begin(), visibleGaps.end());
        const double toDeg = 180.0 / 3.14159265358979323846;
        c.medianGapDeg = visibleGaps[visibleGaps.size() / 2] * toDeg;
        c.p90GapDeg = visibleGaps[visibleGaps.size() * 9 / 10] * toDeg;
        c.maxGapDeg = visibleGaps.back() * toDeg;
    }
    judgeCoverage(c);
    if (image) {
        if (auto st = io::writePng8(*image, render::renderCoverageImage(m_mesh, camera, gaps, fit, 1600, job.threads())); !st)
            notify(Severity::Warning, "the coverage image could not be written: " + st.error().message);
    }
    publish(CoverageChanged{view, c.visible, c.fitted, c.p90GapDeg, c.enough});
    return c;
}

}  // namespace relume::pipeline
