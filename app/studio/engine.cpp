#include "engine.h"

#include <QMetaObject>
#include <chrono>
#include <exception>
#include <set>

#include "io/camera_json.h"
#include "io/journal.h"
#include "io/project_file.h"
#include "model/light.h"
#include "pipeline/capture_run.h"
#include "pipeline/commands.h"
#include "pipeline/project_repair.h"
#include "pipeline/rti_import.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"

namespace relume::studio {
namespace {

using Clock = std::chrono::steady_clock;

// Progress reaches the GUI at most this often: a fit reports per chunk, far more than a bar shows.
constexpr auto kProgressInterval = std::chrono::milliseconds(50);

QString q(const std::string& s) { return QString::fromStdString(s); }

Status failed(const Error& e) { return std::unexpected(e); }

}  // namespace

Engine::Engine(QObject* parent) : QObject(parent) {
    qRegisterMetaType<relume::pipeline::Event>();
    qRegisterMetaType<std::shared_ptr<const VertexGaps>>();
    qRegisterMetaType<QVector<SuggestedLight>>();
    qRegisterMetaType<QVector<ControlFigure>>();
    m_worker = new QObject;
    m_worker->moveToThread(&m_thread);
    connect(&m_thread, &QThread::finished, m_worker, &QObject::deleteLater);
    m_thread.setObjectName("relume-engine");
    m_thread.start();
}

Engine::~Engine() {
    cancel();
    // The session goes on the worker: its lock, snapshots and GPU objects belong there.
    QMetaObject::invokeMethod(m_worker, [this] {
        m_session.reset();
        m_computeContext.reset();  // after the session's GPU objects, on the thread it is current on
    }, Qt::BlockingQueuedConnection);
    m_thread.quit();
    m_thread.wait();
}

void Engine::cancel() {
    m_generation.fetch_add(1);
    m_cancel = true;
}

Job Engine::makeJob() {
    struct Last {
        Clock::time_point at{};
        std::string stage;
    };
    auto last = std::make_shared<Last>();
    return Job(
        [this, last](double fraction, const std::string& stage) {
            const auto now = Clock::now();
            // A new stage always shows (the operator sees what runs); within one, every 50 ms.
            if (fraction < 1.0 && stage == last->stage && now - last->at < kProgressInterval) return;
            last->at = now;
            last->stage = stage;
            emit progress(q(stage), fraction, true);
        },
        &m_cancel);
}

void Engine::post(const QString& what, std::function<Status(const Job&)> work, bool needsSession, bool droppable) {
    if (m_pending.fetch_add(1) == 0) emit busyChanged(true);
    const std::uint64_t generation = m_generation.load();
    QMetaObject::invokeMethod(m_worker, [this, what, work = std::move(work), needsSession, generation, droppable] {
        // Work posted before a cancel() is dropped; a cancel() from now on stops this one.
        const bool dropped = droppable && generation != m_generation.load();
        m_cancel = dropped;
        Status st;
        try {
            if (dropped) st = fail("cancelled before it started: " + what.toStdString() + " did not run");
            else if (needsSession && !m_session) st = fail("no project is open: open one (File ▸ Open) or create one (File ▸ New)");
            else st = work(makeJob());
        } catch (const Cancelled&) {
            st = fail("cancelled; the project is as it was before " + what.toStdString());
        } catch (const std::exception& e) {
            st = fail("internal error in " + what.toStdString() + ": " + e.what());
        }
        if (m_session) readHistory(*m_session);
        m_pending.fetch_sub(1);
        // finished() first, then idle: decided on the GUI thread, where a slot of finished() may
        // already have queued the next work (then the engine is not idle).
        QMetaObject::invokeMethod(this, [this, what, ok = st.has_value(), message = st ? QString() : q(st.error().message)] {
            emit finished(what, ok, message);
            if (m_pending.load() == 0) emit busyChanged(false);
        }, Qt::QueuedConnection);
    }, Qt::QueuedConnection);
}

void Engine::adopt(pipeline::Session session) {
    m_capture.reset();
    m_session = std::make_unique<pipeline::Session>(std::move(session));
    if (m_computeOnGpu) {
        if (!m_computeContext) {
            auto made = gpu::createHeadlessContext();
            if (made) m_computeContext = std::move(*made);
            else emit notice(1, "no GPU to compute on (" + q(made.error().message) + "): the CPU computes");
        }
        if (m_computeContext) {
            if (auto st = m_computeContext->makeCurrent(); !st) {
                emit notice(1, "the GPU cannot be used (" + q(st.error().message) + "): the CPU computes");
            } else if (auto used = m_session->useGpu(*m_computeContext); !used) {
                emit notice(1, "the GPU cannot compute (" + q(used.error().message) + "): the CPU computes");
            } else {
                emit notice(0, "computing on the GPU: " + q(m_computeContext->info().describe()));
            }
        }
    }
    auto board = m_session->snapshots();
    auto mesh = std::make_shared<const model::Mesh>(m_session->mesh());
    const QString folder = q(m_session->folder().string());
    const bool writable = m_session->writable();
    // GUI-side fields are written on the GUI thread (queued), before `opened` reaches anyone.
    QMetaObject::invokeMethod(this, [this, board, mesh, folder, writable] {
        m_board = board;
        m_mesh = mesh;
        m_folder = folder;
        m_writable = writable;
        emit opened(folder, writable);
        emit projectChanged();
    }, Qt::QueuedConnection);
}

void Engine::resetSession() {
    m_capture.reset();  // it refers to the session
    m_session.reset();
    QMetaObject::invokeMethod(this, [this] {
        m_board.reset();
        m_mesh.reset();
        m_folder.clear();
        m_writable = false;
        m_history = {};
        emit closed();
        emit historyChanged();
    }, Qt::QueuedConnection);
}

void Engine::readHistory(const pipeline::Session& s) {
    History h;
    if (auto journal = s.history()) {
        std::map<std::int64_t, std::string> summaries;
        for (const auto& e : *journal) summaries[e.seq] = e.summary;
        const io::UndoStacks stacks = io::undoStacks(*journal);
        for (const auto& item : stacks.done) h.done.emplace_back(item.command, q(summaries[item.command]));
        for (const auto& item : stacks.undone) h.undone.emplace_back(item.command, q(summaries[item.command]));
    }
    QMetaObject::invokeMethod(this, [this, h] {
        m_history = h;
        emit historyChanged();
    }, Qt::QueuedConnection);
}

namespace {

// The Session's events as the GUI takes them: progress as progress, notices as notices, the rest
// as they are; the board's changes as projectChanged / modelChanged.
pipeline::EventHandler forward(Engine* engine) {
    return [engine](const pipeline::Event& e) {
        if (std::holds_alternative<pipeline::Progress>(e)) return;  // the job's throttled progress shows it
        if (const auto* n = std::get_if<pipeline::Notice>(&e))
            emit engine->notice(static_cast<int>(n->severity), q(n->text));
        emit engine->sessionEvent(e);
        if (std::holds_alternative<pipeline::ProjectCommitted>(e)) emit engine->projectChanged();
        if (std::holds_alternative<pipeline::ModelRefitted>(e)) emit engine->modelChanged();
    };
}

bool anyFitPhotoWithLight(const model::Project& p) {
    for (const auto& photo : p.photos)
        if (photo.role == model::PhotoRole::Fit && photo.lightLp && photo.lightStatus != model::LightStatus::Failed)
            return true;
    return false;
}

// A fit when there is something to fit: a project without fit photos is not an error to show.
Status fitIfAny(pipeline::Session& s, const Job& job) {
    if (!anyFitPhotoWithLight(s.project())) return {};
    auto fitted = s.fit(job);
    if (!fitted) return failed(fitted.error());
    return {};
}

// The view's photos' lights from its (new) spheres, then the model again.
Status lightsFromSpheres(pipeline::Session& s, int view, const Job& job) {
    auto d = s.detectLights(view, false, job);
    if (!d) return failed(d.error());
    return fitIfAny(s, job);
}

}  // namespace

Status Engine::openOnWorker(const QString& folder, bool write, const Job& job) {
    resetSession();
    // Files the manifest names that are not in the folder: the GUI offers to locate them.
    if (auto missing = pipeline::findMissingFiles(folder.toStdString()); missing && !missing->empty()) {
        QStringList files;
        for (const auto& f : missing->files) files << q(f);
        emit missingFiles(folder, files, missing->mesh);
    }
    pipeline::OpenOptions options;
    options.write = write;
    options.readNewerSchema = !write;  // a look is always possible
    options.command = "relume-studio";
    options.events = forward(this);
    auto s = pipeline::Session::open(folder.toStdString(), options);
    // A folder the studio may not write, one another program is changing, or a project of a
    // newer Relume: still worth a look, read-only.
    const auto code = s ? ErrorCode::Other : s.error().code;
    if (!s && write && (code == ErrorCode::ReadOnly || code == ErrorCode::Busy || code == ErrorCode::NewerSchema)) {
        if (code != ErrorCode::NewerSchema) emit notice(1, q(s.error().message) + " — opened read-only for now");
        options.write = false;
        options.readNewerSchema = true;
        s = pipeline::Session::open(folder.toStdString(), options);
    }
    if (!s) return failed(s.error());
    adopt(std::move(*s));
    return fitIfAny(*m_session, job);
}

void Engine::open(const QString& folder, bool write) {
    post("open", [this, folder, write](const Job& job) { return openOnWorker(folder, write, job); }, false);
}

void Engine::restoreMissingFiles(const QString& folder, const QString& searchFolder) {
    post("restore files", [this, folder, searchFolder](const Job& job) -> Status {
        resetSession();  // the project's lock is the restore's while it copies
        auto report = pipeline::restoreMissingFiles(folder.toStdString(), searchFolder.toStdString());
        if (!report) return failed(report.error());
        for (const auto& n : report->notes) emit notice(1, q(n));
        emit notice(report->stillMissing.empty() ? 0 : 1,
                    QString("restored %1 file(s) from %2%3").arg(report->restored.size()).arg(searchFolder)
                        .arg(report->stillMissing.empty() ? QString()
                                                          : QString("; still missing: %1").arg(q(report->stillMissing.front()) +
                                                                (report->stillMissing.size() > 1 ? " …" : ""))));
        return openOnWorker(folder, true, job);
    }, false);
}

void Engine::create(const NewProjectRequest& r) {
    post("new project", [this, r](const Job& job) -> Status {
        resetSession();
        pipeline::OpenOptions options;
        options.command = "relume-studio";
        options.events = forward(this);
        auto s = pipeline::Session::create(r.folder.toStdString(), r.mesh.toStdString(), {}, options);
        if (!s) return failed(s.error());
        auto view = pipeline::addView(*s, r.view);
        if (!view) {
            adopt(std::move(*s));  // the project exists: keep it open, the view can be added again
            return failed(view.error());
        }
        if (!r.chartPhoto.isEmpty()) {
            pipeline::ViewColorRequest colour;
            colour.file = r.chartPhoto.toStdString();
            if (auto c = s->calibrateColor(view->view, colour, job); !c)
                emit notice(1, "the colour chart was not calibrated: " + q(c.error().message));
        }
        adopt(std::move(*s));
        return {};
    }, false);
}

void Engine::close() {
    post("close", [this](const Job&) -> Status {
        resetSession();
        return {};
    }, false);
}

void Engine::importRti(const QString& projectFolder, const QString& rtiFolder) {
    post("import RTI", [this, projectFolder, rtiFolder](const Job& job) -> Status {
        resetSession();
        pipeline::RtiImportOptions options;
        options.controlEvery = 8;
        auto imported = pipeline::importRti(projectFolder.toStdString(), rtiFolder.toStdString(), options, job);
        if (!imported) return failed(imported.error());
        for (const auto& n : imported->notes) emit notice(0, q(n));
        imported->session.subscribe(forward(this));
        adopt(std::move(imported->session));
        return fitIfAny(*m_session, job);
    }, false);
}

Status Engine::refitAfterAdding(pipeline::Session& s, const std::vector<int>& ids, const Job& job) {
    // Lights from the spheres for the new photos that came without one.
    // (detectLights finds the view's spheres first when it has none yet.)
    std::set<int> views;
    for (int id : ids)
        if (const auto* p = s.project().findPhoto(id); p && !p->lightLp) views.insert(p->view);
    for (int v : views)
        if (auto d = s.detectLights(v, false, job); !d)
            emit notice(1, q(d.error().message) + "; the photos wait for their lights: import an .lp (File ▸ Import "
                                                  "lights), draw the sphere (Calibration) or set them by hand");
    const bool hasModel = s.snapshots()->model() != nullptr;
    if (!hasModel) return fitIfAny(s, job);
    // One photo at a time, O(vertices) each: the operator sees the model after every photo.
    for (int id : ids) {
        const auto* p = s.project().findPhoto(id);
        if (!p || p->role != model::PhotoRole::Fit || !p->lightLp || p->lightStatus == model::LightStatus::Failed ||
            !s.viewAligned(p->view))
            continue;
        if (auto r = s.ingest(id, job); !r) emit notice(1, "photo " + QString::number(id) + ": " + q(r.error().message));
    }
    return {};
}

void Engine::addPhotos(int view, const QStringList& files, model::PhotoRole role, const QString& lpFile) {
    post("add photos", [this, view, files, role, lpFile](const Job& job) -> Status {
        auto& s = *m_session;
        pipeline::AddPhotos command;
        command.view = view;
        for (const auto& f : files) command.files.push_back(f.toStdString());
        command.role = role;
        if (!lpFile.isEmpty()) command.lights.lpFile = lpFile.toStdString();
        if (auto st = command.apply(s, job); !st) return st;
        return refitAfterAdding(s, command.added, job);
    });
}

void Engine::importLights(int view, const QString& lpFile) {
    post("import lights", [this, view, lpFile](const Job& job) -> Status {
        auto& s = *m_session;
        auto r = s.importLp(view, lpFile.toStdString());
        if (!r) return failed(r.error());
        return fitIfAny(s, job);
    });
}

void Engine::importCamera(int view, const QString& cameraFile) {
    post("import camera", [this, view, cameraFile](const Job& job) -> Status {
        auto& s = *m_session;
        auto c = io::readCameraFile(cameraFile.toStdString());
        if (!c) return failed(c.error());
        if (auto st = s.setCamera(view, *c, "imported"); !st) return st;
        return fitIfAny(s, job);
    });
}

void Engine::fit() {
    post("fit", [this](const Job& job) -> Status {
        auto& s = *m_session;
        auto fitted = s.fit(job);
        if (!fitted) return failed(fitted.error());
        return {};
    });
}

void Engine::runCommand(const QString& what, std::shared_ptr<pipeline::Command> command) {
    post(what, [this, command](const Job& job) -> Status {
        auto& s = *m_session;
        if (auto st = command->apply(s, job); !st) return st;
        return fitIfAny(s, job);
    });
}

void Engine::setRole(const std::vector<int>& photos, model::PhotoRole role) {
    auto command = std::make_shared<pipeline::SetRole>();
    command->photos = photos;
    command->role = role;
    runCommand("set role", command);
}

void Engine::removePhotos(const std::vector<int>& photos) {
    auto command = std::make_shared<pipeline::RemovePhotos>();
    command->photos = photos;
    runCommand("remove photos", command);
}

void Engine::setLight(int photo, const Eigen::Vector3d& lightLp) {
    auto command = std::make_shared<pipeline::SetLight>();
    command->photo = photo;
    command->lightLp = lightLp;
    runCommand("set light", command);
}

void Engine::redetectLight(int photo) {
    post("detect light", [this, photo](const Job& job) -> Status {
        auto& s = *m_session;
        const auto* p = s.project().findPhoto(photo);
        if (!p) return fail(ErrorCode::NotFound, "no photo " + std::to_string(photo));
        const int view = p->view;
        if (s.project().views[view].spheres.empty())
            return fail(ErrorCode::NoSphere, "view \"" + s.project().views[view].name +
                                                 "\" has no chrome sphere: find or draw it in the calibration dock first");
        // Clearing the light and finding it again: one change, undone as one.
        auto st = s.inOneEntry("light detect", "detected the light of photo " + std::to_string(photo) + " again",
                               {{"photo", photo}}, [&]() -> Status {
            if (auto c = s.clearLight(photo); !c) return c;
            auto d = s.detectLights(view, false, job);
            if (!d) return failed(d.error());
            return {};
        });
        if (!st) return st;
        return fitIfAny(s, job);
    });
}

void Engine::findSpheres(int view, int photo) {
    post("find spheres", [this, view, photo](const Job& job) -> Status {
        auto& s = *m_session;
        auto found = s.findSpheres(view, photo >= 0 ? std::optional<int>(photo) : std::nullopt);
        if (!found) return failed(found.error());
        return lightsFromSpheres(s, view, job);
    });
}

void Engine::setSpheres(int view, const std::vector<model::SphereOutline>& spheres) {
    post("set spheres", [this, view, spheres](const Job& job) -> Status {
        auto& s = *m_session;
        if (auto st = s.setSpheres(view, spheres); !st) return st;
        return lightsFromSpheres(s, view, job);
    });
}

void Engine::alignView(int view, int photo) {
    post("align", [this, view, photo](const Job& job) -> Status {
        auto& s = *m_session;
        pipeline::AlignRequest request;
        if (photo >= 0) request.photoId = photo;
        auto r = s.alignView(view, request, job);
        if (!r) return failed(r.error());
        emit notice(0, r->saved ? QString("view %1 aligned: the camera moved %2 px on average; Undo takes it back")
                                      .arg(view).arg(r->totalChangePx, 0, 'f', 2)
                                : QString("view %1 kept its camera: the refinement did not converge").arg(view));
        return r->saved ? fitIfAny(s, job) : Status{};
    });
}

void Engine::undo() {
    post("undo", [this](const Job& job) -> Status {
        auto& s = *m_session;
        auto e = s.undo();
        if (!e) return failed(e.error());
        return fitIfAny(s, job);
    });
}

void Engine::redo() {
    post("redo", [this](const Job& job) -> Status {
        auto& s = *m_session;
        auto e = s.redo();
        if (!e) return failed(e.error());
        return fitIfAny(s, job);
    });
}

void Engine::exportModel(const QString& path, pipeline::ExportFormat format) {
    post("export", [this, path, format](const Job& job) -> Status {
        auto& s = *m_session;
        if (auto st = s.checkOutput(path.toStdString(), "the export file"); !st) return st;
        auto model = s.snapshots()->model();
        if (!model) {
            if (auto st = fitIfAny(s, job); !st) return st;
            model = s.snapshots()->model();
        }
        if (!model) return fail("nothing to export yet: add photos with their lights and fit first");
        if (auto st = pipeline::exportModel(s, model->fit, path.toStdString(), format); !st) return st;
        emit exported(path);
        return {};
    });
}

void Engine::suggest(int view, const QString& candidatesLp) {
    post("suggest", [this, view, candidatesLp](const Job& job) -> Status {
        auto& s = *m_session;
        if (view < 0 || view >= static_cast<int>(s.project().views.size()))
            return fail(ErrorCode::NotFound, "the project has no view " + std::to_string(view) + ": add one first");
        if (!s.snapshots()->model()) return fail("no model to suggest from yet: add photos with their lights first");
        if (auto st = s.requireAligned(view); !st) return st;
        pipeline::SuggestRequest request;
        if (!candidatesLp.isEmpty()) request.candidates = candidatesLp.toStdString();
        auto r = s.suggestLight(view, request, job);
        if (!r) return failed(r.error());
        QVector<SuggestedLight> lights;
        const auto& camera = s.project().views[view].camera;
        for (const auto& l : r->result.ranked) {
            if (lights.size() == 3) break;
            lights.push_back({model::worldToLp(l.light.world, camera), l.meanGainDeg});
        }
        emit suggestions(view, lights);
        return {};
    });
}

void Engine::validate() {
    post("validate", [this](const Job& job) -> Status {
        auto& s = *m_session;
        auto model = s.snapshots()->model();
        if (!model) return fail("nothing to validate yet: fit the model first");
        auto r = pipeline::validate(s, model->fit, io::cacheFolder(s.folder()) / "validation", job);
        if (!r) return failed(r.error());
        QVector<ControlFigure> photos;
        for (const auto& c : r->photos)
            photos.push_back({c.photo, q(c.file), q(c.errorMap.string()), c.psnrSrgb, c.psnrLinear});
        for (const auto& n : r->notes) emit notice(0, q(n));
        emit validationReady(photos, r->meanPsnrSrgb);
        return {};
    });
}

void Engine::computeGaps(int view) {
    post("coverage", [this, view](const Job& job) -> Status {
        auto& s = *m_session;
        auto gaps = std::make_shared<VertexGaps>();
        if (view < 0 || view >= static_cast<int>(s.project().views.size()))
            return fail(ErrorCode::NotFound, "the project has no view " + std::to_string(view) + ": add one first");
        gaps->view = view;
        if (auto m = s.snapshots()->model()) gaps->modelVersion = m->version;
        gaps->gapDeg = s.vertexGapsDeg(view, job);
        emit gapsReady(std::move(gaps));
        return {};
    });
}

void Engine::setComputeOnGpu(bool gpu) {
    post("device", [this, gpu](const Job& job) -> Status {
        if (m_computeOnGpu == gpu) return {};
        m_computeOnGpu = gpu;
        if (!m_session) return {};
        // The session's stages are built for one device: the project is opened again.
        const QString folder = q(m_session->folder().string());
        const bool write = m_session->writable();
        return openOnWorker(folder, write, job);
    }, false);
}

void Engine::run(const QString& what, std::function<Status(pipeline::Session&)> work) {
    post(what, [this, work = std::move(work)](const Job&) { return work(*m_session); });
}

}  // namespace relume::studio
