#pragma once
// The studio's side of the engine: one pipeline::Session on a worker thread (session.h,
// "Threads"). The GUI thread asks for work with the calls below; each is queued on the worker and
// runs there in order, one at a time, and ends with finished(). What the session tells (its
// events, progress, notices) is emitted on the worker: connect with a receiver (context object)
// of the GUI thread, so that it arrives queued; finished(), busyChanged(), opened(), closed(),
// projectChanged() after an open and historyChanged() are emitted on the GUI thread. What the GUI
// draws it reads from the snapshots board, never from the Session. No widget calls the
// pipeline: they call this.
#include <Eigen/Core>
#include <QObject>
#include <QString>
#include <QStringList>
#include <QThread>
#include <QVector>
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "capture/camera_thread.h"
#include "gpu/context.h"
#include "model/project.h"
#include "pipeline/events.h"
#include "pipeline/model_export.h"
#include "pipeline/snapshots.h"
#include "pipeline/view_setup.h"

namespace relume::pipeline {
class CaptureRun;
class Command;
class Session;
}

namespace relume::studio {

// A next light for the dial: lp frame of its view, the expected gain as the suggestion reports it.
struct SuggestedLight {
    Eigen::Vector3d lightLp = Eigen::Vector3d::UnitZ();
    double gain = 0;
};

// Per control photo, as the validation dock shows it.
struct ControlFigure {
    int photo = 0;
    QString file, errorMap;
    double psnrSrgb = 0, psnrLinear = 0;
};

// Per-vertex data a display mode needs from the worker (the sample store lives there).
struct VertexGaps {
    int view = 0;
    std::uint64_t modelVersion = 0;
    std::vector<float> gapDeg;  // per vertex; NaN where the vertex faces away from the view
};

struct NewProjectRequest {
    QString folder, mesh;
    pipeline::NewView view;
    QString chartPhoto;  // optional: a colour chart photo of the first view
};

class Engine : public QObject {
    Q_OBJECT
public:
    explicit Engine(QObject* parent = nullptr);
    // Cancels what runs, waits for the worker and closes the session (its lock released).
    ~Engine() override;

    // ---- Work, queued on the worker (GUI thread) ----
    void open(const QString& folder, bool write = true);
    // Copies the project's missing files back from `searchFolder` (pipeline/project_repair.h),
    // then opens the project again.
    void restoreMissingFiles(const QString& folder, const QString& searchFolder);
    void create(const NewProjectRequest& request);
    void close();
    // Adds the photos as one command, their lights from `lpFile` when given (else from the view's
    // spheres), then refits one photo at a time.
    void addPhotos(int view, const QStringList& files, model::PhotoRole role = model::PhotoRole::Fit,
                   const QString& lpFile = {});
    void importRti(const QString& projectFolder, const QString& rtiFolder);
    void importLights(int view, const QString& lpFile);
    void importCamera(int view, const QString& cameraFile);
    void fit();
    void setRole(const std::vector<int>& photos, model::PhotoRole role);
    void removePhotos(const std::vector<int>& photos);
    void setLight(int photo, const Eigen::Vector3d& lightLp);
    void redetectLight(int photo);
    void findSpheres(int view, int photo);
    void setSpheres(int view, const std::vector<model::SphereOutline>& spheres);
    void alignView(int view, int photo);
    void undo();
    void redo();
    void exportModel(const QString& path, pipeline::ExportFormat format);
    void suggest(int view, const QString& candidatesLp = {});
    void validate();
    void computeGaps(int view);
    // Where the engine computes (projection, moments, fit): the GPU through a headless EGL context
    // of the worker's own, or the CPU. Applies from the next open (an open project is opened
    // again). Without a usable GPU the CPU computes, with a notice.
    void setComputeOnGpu(bool gpu);
    // Tethered capture (capture_controller.h brings the camera's events here). startCapture first
    // registers what an earlier capture left complete in incoming/; each staged file is then
    // registered the moment it arrives, and a shot's photos are lit, projected and refitted once
    // the shot has brought all its files (pipeline/capture_run.h).
    void startCapture(int view);
    void captureEvent(const capture::CaptureEvent& event);
    void stopCapture();
    // Runs `work` on the worker with the session (tests, and reads the GUI needs once).
    void run(const QString& what, std::function<Status(pipeline::Session&)> work);

    // Stops the running work (it throws Cancelled at its next check; nothing changes) and drops
    // the work queued before this call (each ends with finished(false, "cancelled ...")).
    void cancel();
    bool busy() const { return m_pending.load() > 0; }
    bool hasProject() const { return m_board != nullptr; }
    bool writable() const { return m_writable; }
    QString folder() const { return m_folder; }
    // The board of the open session; null while none is open. Read from the GUI thread.
    std::shared_ptr<const pipeline::Snapshots> board() const { return m_board; }
    // The mesh of the open session (immutable for its lifetime), for the viewport.
    std::shared_ptr<const model::Mesh> mesh() const { return m_mesh; }
    // The journal's newest command in effect and newest undone, as the undo stack shows them.
    struct History {
        std::vector<std::pair<std::int64_t, QString>> done, undone;  // seq, summary; newest last
    };
    const History& history() const { return m_history; }

signals:
    void opened(const QString& folder, bool writable);
    void closed();
    void sessionEvent(const relume::pipeline::Event& event);
    void notice(int severity, const QString& text);
    void busyChanged(bool busy);
    void progress(const QString& stage, double fraction, bool cancellable);
    // Every queued call ends with this: its name, whether it worked, and the error when not.
    void finished(const QString& what, bool ok, const QString& message);
    void projectChanged();
    void modelChanged();
    void historyChanged();
    void suggestions(int view, const QVector<relume::studio::SuggestedLight>& lights);
    void validationReady(const QVector<relume::studio::ControlFigure>& photos, double meanPsnrSrgb);
    void gapsReady(std::shared_ptr<const relume::studio::VertexGaps> gaps);
    void exported(const QString& path);
    // One captured photo processed (its light, the refit): the file and a line for the status.
    // Emitted on the worker.
    void shotProcessed(int photo, const QString& file, const QString& summary, bool ok);
    // Opening found files the manifest names missing from the folder (the mesh among them: the
    // open will fail until it is back). Emitted on the worker.
    void missingFiles(const QString& folder, const QStringList& files, bool meshMissing);

private:
    // Queues `work` on the worker; it runs with the open session (fails when none is open).
    // `work` uses m_session (set, unless needsSession is false).
    // `droppable` false: a cancel() does not drop it before it starts (a captured shot's
    // registration must not wait for the next capture).
    void post(const QString& what, std::function<Status(const Job&)> work, bool needsSession = true,
              bool droppable = true);
    // A user's command (one journal entry), then the model again.
    void runCommand(const QString& what, std::shared_ptr<pipeline::Command> command);
    Status openOnWorker(const QString& folder, bool write, const Job& job);
    Status refitAfterAdding(pipeline::Session& s, const std::vector<int>& ids, const Job& job);
    void adopt(pipeline::Session session);
    // Closes the session on the worker and tells the GUI side (the board gone, closed()).
    void resetSession();
    void readHistory(const pipeline::Session& s);
    Job makeJob();

    QThread m_thread;
    QObject* m_worker = nullptr;  // lives on m_thread; queued work runs in its event loop
    std::unique_ptr<pipeline::Session> m_session;  // the worker's alone
    std::unique_ptr<pipeline::CaptureRun> m_capture;  // the worker's; refers to m_session
    std::unique_ptr<gpu::Context> m_computeContext;  // the worker's, current there; outlives m_session
    bool m_computeOnGpu = false;                     // the worker's
    std::atomic<int> m_pending{0};
    std::atomic<bool> m_cancel{false};
    std::atomic<std::uint64_t> m_generation{0};  // cancel() counts up: work posted before it is dropped
    // Written on the worker, read on the GUI thread only after the signal that follows the write
    // (queued signals order them).
    std::shared_ptr<const pipeline::Snapshots> m_board;
    std::shared_ptr<const model::Mesh> m_mesh;
    QString m_folder;
    bool m_writable = false;
    History m_history;
};

}  // namespace relume::studio

Q_DECLARE_METATYPE(relume::pipeline::Event)
Q_DECLARE_METATYPE(std::shared_ptr<const relume::studio::VertexGaps>)
