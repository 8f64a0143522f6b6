// relume-studio-bench: the studio's figures (docs/benchmarks.md "Studio"), Google Benchmark under
// a QApplication (run it on a display; headless: xvfb-run). Not part of the product.
//
//   photo_added_to_viewport/<vertices>: a photo of a synthetic capture added through the engine
//     as the studio adds a dropped photo (one command), its light found on the chrome sphere, its
//     samples projected, the model refitted, and the viewport's next relit frame drawn; counters
//     give each stage's share of the wall time, from the engine's progress stages.
//   viewport_frame/<vertices>/<dragging>: one relit frame of the viewport at the view's size (the
//     GPU renderer's compute passes, the shadow map, the draw and the read back that grab() does);
//     dragging 1: the lighter frames drawn while the user drags (half resolution and shadow map).
#include <benchmark/benchmark.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QThread>
#include <cmath>
#include <filesystem>
#include <map>

#include "engine.h"
#include "io/camera_json.h"
#include "io/ply_export.h"
#include "studio_resources.h"
#include "synth/acquisition.h"
#include "synth/materials.h"
#include "synth/shapes.h"
#include "viewport/viewport.h"

namespace fs = std::filesystem;
using namespace relume;

namespace {

constexpr int kWidth = 1600, kHeight = 1200;  // 1.9 MP photos
constexpr int kStartPhotos = 6;               // in the project before the timed photos

// Runs the event loop until `done`, sleeping a millisecond between passes: a busy loop here
// would take one of the two cores from the engine and the renderer it measures.
bool spinUntil(const std::function<bool()>& done, double seconds = 600) {
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > seconds * 1000) return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents, 5);
        QThread::msleep(1);
    }
    return true;
}

void waitIdle(studio::Engine& engine) {
    spinUntil([&] { return !engine.busy(); });
    QCoreApplication::processEvents();
}

// A wavy grid of about `vertices` vertices, photographed with a chrome sphere in the corner.
struct Workload {
    fs::path folder, mesh, camera;
    std::vector<fs::path> photos;
};

Workload makeWorkload(int vertices, int photos) {
    Workload w;
    w.folder = fs::temp_directory_path() / ("relume-studio-bench-" + std::to_string(vertices));
    fs::remove_all(w.folder);
    fs::create_directories(w.folder);
    const int side = static_cast<int>(std::lround(std::sqrt(double(vertices))));
    const model::Mesh mesh = synth::makeWavyGrid(side, side, 0.15f);
    w.mesh = w.folder / "grid.ply";
    if (!io::writeMeshPly(w.mesh, mesh)) throw std::runtime_error("cannot write the mesh");
    synth::AcquisitionSpec spec;
    spec.width = kWidth;
    spec.height = kHeight;
    spec.fitLights = photos;
    spec.controlLights = 0;
    const auto material = synth::CoefficientMaterial::smooth(mesh, model::ReflectanceModel::CosCubic);
    auto files = synth::writeAcquisition(w.folder / "acq", mesh, material, spec);
    if (!files) throw std::runtime_error(files.error().message);
    w.camera = files->camera;
    w.photos = files->fitPhotos;
    return w;
}

// A studio engine and viewport on a new project of the workload, with its first photos in.
struct Studio {
    studio::Engine engine;
    studio::Viewport viewport;
    explicit Studio(const Workload& w, int startPhotos) {
        studio::NewProjectRequest r;
        r.folder = QString::fromStdString((w.folder / "project.relume").string());
        fs::remove_all(w.folder / "project.relume");
        r.mesh = QString::fromStdString(w.mesh.string());
        r.view.camera = w.camera;
        engine.create(r);
        waitIdle(engine);
        QStringList first;
        for (int i = 0; i < startPhotos; ++i) first << QString::fromStdString(w.photos[static_cast<std::size_t>(i)].string());
        engine.addPhotos(0, first);
        waitIdle(engine);
        const auto& camera = engine.board()->project()->project.views[0].camera;
        viewport.setFixedSize(camera.width, camera.height);
        viewport.show();
        viewport.setMesh(engine.mesh());
        viewport.setModel(engine.board()->model());
        viewport.snapToView(camera, {});
        viewport.setLight(Eigen::Vector3d(0.3, 0.4, 0.87).normalized(), camera);
    }
};

// The engine's stages, as the progress labels name them, grouped as the figure asks.
const char* stageGroup(const QString& stage) {
    // Adding a photo decodes it once, checks its size and finds the sphere's highlight in it.
    if (stage.startsWith("checking photos")) return "decode_and_light";
    if (stage.startsWith("photos added")) return "copy_commit";
    if (stage.startsWith("finding highlights")) return "light";
    if (stage.startsWith("depth map") || stage.startsWith("shadow map") || stage.startsWith("sampling")) return "projection";
    if (stage.startsWith("propagating")) return "propagation";
    if (stage.startsWith("fitting")) return "refit";
    return "other";
}

void photoAddedToViewport(benchmark::State& state) {
    const int vertices = static_cast<int>(state.range(0));
    const int timed = static_cast<int>(state.max_iterations);
    const Workload w = makeWorkload(vertices, kStartPhotos + timed + 2);
    Studio s(w, kStartPhotos);
    std::size_t next = kStartPhotos;
    std::map<std::string, double> totals;
    for (auto _ : state) {
        QElapsedTimer clock;
        QString current;
        double currentSince = 0;
        // Engine signals are emitted on the worker: a GUI-thread receiver makes them queued.
        const auto onProgress = QObject::connect(&s.engine, &studio::Engine::progress, &s.viewport, [&](const QString& stage, double, bool) {
            if (stage == current) return;
            const double now = clock.nsecsElapsed() / 1e6;
            // Until the first report, the time goes to the first stage (a stage may report only
            // when its first item is done: adding photos after decoding the first).
            totals[stageGroup(current.isEmpty() && currentSince == 0 ? stage : current)] += now - currentSince;
            current = stage;
            currentSince = now;
        });
        double modelAt = -1, drawnAt = -1;
        // The new model to the viewport here, as the main window does: its next frame is the one timed.
        const auto onModel = QObject::connect(&s.engine, &studio::Engine::modelChanged, &s.viewport, [&] {
            s.viewport.setModel(s.engine.board()->model());
            modelAt = clock.nsecsElapsed() / 1e6;
            if (!current.isEmpty()) totals[stageGroup(current)] += modelAt - currentSince;
            current.clear();
            currentSince = modelAt;
        });
        const auto onFrame = QObject::connect(&s.viewport, &studio::Viewport::frameDrawn, [&](double) {
            if (modelAt >= 0 && drawnAt < 0) drawnAt = clock.nsecsElapsed() / 1e6;
        });
        bool failed = false;
        const auto onFinished = QObject::connect(&s.engine, &studio::Engine::finished, &s.viewport,
                                                 [&](const QString& what, bool ok, const QString& message) {
            if (ok || what != "add photos") return;
            state.SkipWithError(("adding a photo failed: " + message.toStdString()).c_str());
            failed = true;
        });
        clock.start();
        s.engine.addPhotos(0, {QString::fromStdString(w.photos[next++].string())});
        if (!spinUntil([&] { return drawnAt >= 0 || failed; }, 60)) state.SkipWithError("no new frame within 60 s");
        QObject::disconnect(onFinished);
        if (failed || drawnAt < 0) break;
        // The frame is drawn when the GPU has finished it: grab() waits for it.
        (void)s.viewport.grabFramebuffer();
        const double end = clock.nsecsElapsed() / 1e6;
        totals["redraw"] += end - modelAt;
        state.SetIterationTime(end / 1000);
        QObject::disconnect(onProgress);
        QObject::disconnect(onModel);
        QObject::disconnect(onFrame);
        waitIdle(s.engine);  // the suggestion a studio asks for afterwards is not part of the figure
    }
    for (const auto& [stage, ms] : totals) state.counters[stage + "_ms"] = ms / timed;
    state.counters["vertices"] = static_cast<double>(s.engine.mesh()->vertexCount());
    fs::remove_all(w.folder);
}

void viewportFrame(benchmark::State& state) {
    const int vertices = static_cast<int>(state.range(0));
    const bool dragging = state.range(1) != 0;
    const Workload w = makeWorkload(vertices, kStartPhotos);
    Studio s(w, kStartPhotos);
    s.viewport.setInteracting(dragging);
    double angle = 0;
    for (auto _ : state) {
        angle += 0.3;  // a new light each frame, as while dragging the dial
        const Eigen::Vector3d light(0.5 * std::cos(angle), 0.5 * std::sin(angle), 0.8);
        s.viewport.setLight(light.normalized(), s.engine.board()->project()->project.views[0].camera);
        (void)s.viewport.grabFramebuffer();
    }
    state.counters["vertices"] = static_cast<double>(s.engine.mesh()->vertexCount());
    state.counters["paint_ms"] = s.viewport.lastFrameMs();
    state.SetLabel(s.viewport.renderer().toStdString() + " renderer, " + std::to_string(kWidth) + "×" +
                   std::to_string(kHeight) + (dragging ? ", dragging (half resolution)" : ", full frame"));
    fs::remove_all(w.folder);
}

}  // namespace

BENCHMARK(photoAddedToViewport)->Arg(300000)->Iterations(4)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(viewportFrame)->Args({200000, 0})->Args({200000, 1})->Iterations(10)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
    studio::prepareApplication();
    QApplication app(argc, argv);
    studio::initResources();
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
