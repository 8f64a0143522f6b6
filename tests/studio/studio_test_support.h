#pragma once
// Helpers for the studio's GUI tests: the application (a QApplication on the Xvfb display), the
// synthetic demo acquisition (lab::runDemo, smaller), waiting for the engine, and comparing images.
#include <gtest/gtest.h>

#include <QImage>
#include <QString>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace relume::studio {
class Engine;
}

namespace relume::test {

// The demo's acquisition: bunny mesh, camera JSON, .lp lights, fit and control photos (lab/demo.h),
// written once per test binary.
struct DemoAcquisition {
    std::filesystem::path mesh, camera, lights;
    std::vector<std::filesystem::path> fitPhotos, controlPhotos;
};
const DemoAcquisition& demoAcquisition();

// Spins the event loop until the engine has run everything queued (busyChanged(false) came), or
// `seconds` pass (then the test fails). Returns the last finished() of the wait: ok and message.
struct Finished {
    bool ok = false;
    QString what, message;
};
Finished waitIdle(studio::Engine& engine, double seconds = 120);
// Spins the event loop until `done` or `seconds` pass; returns done().
bool waitFor(const std::function<bool()>& done, double seconds = 60);

// Mean absolute difference (0..255, over RGB) and the share of pixels whose largest channel
// difference is above `threshold`, over the pixels where `mask` (the reference's alpha) is set;
// a pixel where only one of the two has the object counts as above.
struct ImageDifference {
    double mean = 0, shareAbove = 0;
    std::size_t pixels = 0;
};
ImageDifference compareOnObject(const QImage& image, const QImage& reference, int threshold);

// Where screenshots kept as test artefacts go (created).
std::filesystem::path artefactFolder();

// Bytes of project.json and the journal, for "the project is as it was" checks.
std::string projectState(const std::filesystem::path& project);

}  // namespace relume::test
