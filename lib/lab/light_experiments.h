#pragma once
// Accuracy of the lights from chrome spheres, shared by `relume bench` and the tests: synthetic
// photos of a sphere (perspective camera, sphere anywhere in the frame, 8-bit sRGB with noise)
// with known lights, and the real chrome sphere of the UW photometric-stereo set.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"

namespace relume::lab {

struct SpherePlacement {
    Eigen::Vector2d imagePosition;  // of the sphere's centre, as fractions of width and height
    double diameterFraction;        // of the image width
};

struct SphereLightSpec {
    int width = 1920, height = 1280;
    double fovYDeg = 40;
    int lights = 60;
    double minElevationDeg = 10, maxElevationDeg = 90;
    double noiseLevels = 1.0;  // Gaussian noise, standard deviation in 8-bit levels
    double lampRadiusDeg = 3.0;  // angular radius of the lamp seen from the object (a 15 cm reflector at 1.5 m)
    std::vector<SpherePlacement> placements = {
        {{0.5, 0.5}, 0.06}, {{0.12, 0.15}, 0.04}, {{0.85, 0.2}, 0.08}, {{0.2, 0.85}, 0.05}, {{0.9, 0.88}, 0.07}};
    unsigned seed = 5;
    bool trueOutline = false;  // use the exact silhouette instead of the detected outline (diagnosis)
};

struct LightAccuracy {
    std::vector<std::string> names;
    std::vector<double> errorsDeg;  // per photo with a light; failed detections are counted apart
    std::size_t failed = 0, doubtful = 0;
    double meanDeg = 0, medianDeg = 0, maxDeg = 0;
    double outlineErrorPx = 0;  // largest centre or radius error of the detected outlines; −1: none found
    void summarise();
};

Expected<LightAccuracy> runSyntheticSphereLights(const SphereLightSpec& spec);

// uw_psm/chrome: the outline given from the set's mask (rim points, as a user would click them),
// the automatic outline compared with it (and used, with useDetectedOutline), orthographic lights
// compared with lights.txt.
Expected<LightAccuracy> runUwChromeLights(const std::filesystem::path& uwPsmFolder, bool useDetectedOutline);

}  // namespace relume::lab
