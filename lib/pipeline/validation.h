#pragma once
// Validation against control photos (METHOD.md "Validation", paper 5.3): each control photo's
// camera and light are rendered with the fitted model and compared with the photo on the
// object's pixels: pixels the model covers, where the photo is not clipped.
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "pipeline/session.h"
#include "render/error_map.h"

namespace relume::pipeline {

struct ControlResult {
    int photo = 0;
    std::string file;
    double psnrSrgb = 0, psnrLinear = 0, rmseLinear = 0, rmseSrgb = 0;
    std::size_t pixels = 0;
    std::filesystem::path errorMap;  // empty when not written
};

struct ValidationReport {
    std::vector<ControlResult> photos;
    double meanPsnrSrgb = 0, meanPsnrLinear = 0, meanRmseLinear = 0, meanRmseSrgb = 0;
    std::vector<std::string> notes;  // control photos left out (their view is not aligned yet)
};

struct ValidationOptions {
    // The RTI tools' protocol instead of the object's pixels: every pixel of the frame counts
    // (clipped, unmodelled and background pixels too), the render quantised to 8-bit sRGB as a
    // saved image would be; with `pixelStep` 2, every second pixel in both directions.
    bool allPixels = false;
    int pixelStep = 1;
    // Comparing two fits on the same pixels: only pixels this other fit models count as well.
    const fit::FitResult* alsoModelledBy = nullptr;
};

// Writes error maps (PNG) into errorMapFolder when it is not empty. Control photos of a view whose
// pose is a placeholder are left out with a note. Fails when the project has no control photo
// with a light, or only such ones.
Expected<ValidationReport> validate(const Session& session, const fit::FitResult& fit,
                                    const std::filesystem::path& errorMapFolder,
                                    const Job& job = Job::quiet());
Expected<ValidationReport> validate(const Session& session, const fit::FitResult& fit,
                                    const std::filesystem::path& errorMapFolder,
                                    const ValidationOptions& options, const Job& job = Job::quiet());

}  // namespace relume::pipeline
