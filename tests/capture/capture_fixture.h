#pragma once
// What the capture tests share: a synthetic acquisition (an icosphere beside a chrome sphere, each
// fit light a JPEG as a camera writes it, with its true light) and a fresh project with its view.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/session.h"
#include "support/test_support.h"

namespace relume::test {

struct CaptureScene {
    std::filesystem::path mesh, camera;
    std::vector<std::filesystem::path> jpegs;  // one per fit light, as a camera writes them
    std::vector<Eigen::Vector3d> truth;        // each JPEG's light, lp frame
};

// Built once per test process (in its own temporary folder).
const CaptureScene& captureScene();

// A new project at `folder` with the scene's mesh and view "front" (camera known, aligned).
pipeline::Session makeCaptureProject(const std::filesystem::path& folder);

// How far a light from the sphere may be from the truth on these 320×240 JPEGs (the sphere spans
// ~40 pixels; a low light's highlight sits near its rim).
constexpr double kSphereLightToleranceDeg = 4.0;

// The angle between two directions, degrees.
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// A linear DNG (PhotometricInterpretation LinearRaw, 16-bit RGB, the camera's colours linear sRGB)
// of a linear RGB float image: a RAW file LibRaw decodes back to the same values, for a RAW+JPEG
// pair whose RAW holds the scene's chrome sphere (the real CR2 of tests/data holds none).
void writeLinearDng(const std::filesystem::path& file, const cv::Mat& linearRgb);

// The JPEG's bytes with a comment segment after its SOI marker, padded to exactly `size` bytes:
// every shot served by the virtual camera must keep the size it had when the camera started.
std::vector<unsigned char> paddedJpeg(const std::filesystem::path& jpeg, std::size_t size);

}  // namespace relume::test
