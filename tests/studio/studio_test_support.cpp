#include "studio/studio_test_support.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QSignalSpy>
#include <QThread>
#include <fstream>
#include <sstream>

#include "engine.h"
#include "lab/demo.h"
#include "support/test_support.h"

namespace fs = std::filesystem;

namespace relume::test {

const DemoAcquisition& demoAcquisition() {
    static const DemoAcquisition acquisition = [] {
        static TempDir dir("relume-studio-demo");
        lab::DemoOptions options;
        options.out = dir / "demo";
        options.mesh = samplePath("meshes/bunny/bun_zipper_res2.ply");  // the demo's own sample: every clone has it
        options.fitPhotos = 16;
        options.controlPhotos = 3;
        options.width = 320;
        options.height = 240;
        auto report = lab::runDemo(options);
        EXPECT_TRUE(report) << (report ? "" : report.error().message);
        DemoAcquisition a;
        const fs::path folder = options.out / "acquisition";
        a.mesh = options.mesh;
        a.camera = folder / "camera.json";
        a.lights = folder / "lights.lp";
        for (const auto& entry : fs::directory_iterator(folder)) {
            const std::string name = entry.path().filename().string();
            if (name.starts_with("photo_")) a.fitPhotos.push_back(entry.path());
            if (name.starts_with("control_")) a.controlPhotos.push_back(entry.path());
        }
        std::sort(a.fitPhotos.begin(), a.fitPhotos.end());
        std::sort(a.controlPhotos.begin(), a.controlPhotos.end());
        return a;
    }();
    return acquisition;
}

bool waitFor(const std::function<bool()>& done, double seconds) {
    QElapsedTimer timer;
    timer.start();
    while (!done()) {
        if (timer.elapsed() > seconds * 1000) return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
        QThread::msleep(2);
    }
    return true;
}

Finished waitIdle(studio::Engine& engine, double seconds) {
    Finished last;
    bool idle = false;
    const auto a = QObject::connect(&engine, &studio::Engine::finished, [&](const QString& what, bool ok, const QString& m) {
        last = {ok, what, m};
    });
    const auto b = QObject::connect(&engine, &studio::Engine::busyChanged, [&](bool busy) { idle = !busy; });
    // Already idle with nothing queued: nothing will come.
    if (!engine.busy()) idle = true;
    const bool done = waitFor([&] { return idle; }, seconds);
    QCoreApplication::processEvents();  // what the last task emitted after its finished()
    QObject::disconnect(a);
    QObject::disconnect(b);
    EXPECT_TRUE(done) << "the engine was still busy after " << seconds << " s";
    return last;
}

ImageDifference compareOnObject(const QImage& image, const QImage& reference, int threshold) {
    ImageDifference d;
    const QImage a = image.convertToFormat(QImage::Format_RGBA8888), b = reference.convertToFormat(QImage::Format_RGBA8888);
    EXPECT_EQ(a.size(), b.size());
    if (a.size() != b.size()) return d;
    std::size_t above = 0;
    double sum = 0;
    for (int y = 0; y < a.height(); ++y) {
        const uchar* pa = a.constScanLine(y);
        const uchar* pb = b.constScanLine(y);
        for (int x = 0; x < a.width(); ++x) {
            if (pb[4 * x + 3] == 0) continue;  // off the object in the reference
            ++d.pixels;
            int largest = 0;
            for (int c = 0; c < 3; ++c) {
                const int diff = std::abs(int(pa[4 * x + c]) - int(pb[4 * x + c]));
                sum += diff;
                largest = std::max(largest, diff);
            }
            above += largest > threshold;
        }
    }
    if (d.pixels) {
        d.mean = sum / (3.0 * d.pixels);
        d.shareAbove = double(above) / d.pixels;
    }
    return d;
}

fs::path artefactFolder() {
    const fs::path folder = fs::path(RELUME_STUDIO_ARTEFACTS);
    fs::create_directories(folder);
    return folder;
}

std::string projectState(const fs::path& project) {
    std::string state = readText(project / "project.json");
    if (fs::exists(project / "journal.jsonl")) {
        state.append("\n--journal--\n");
        state.append(readText(project / "journal.jsonl"));
    }
    for (const auto& entry : fs::recursive_directory_iterator(project / "photos")) {
        state.push_back('\n');
        state.append(entry.path().filename().string());
    }
    return state;
}

}  // namespace relume::test
