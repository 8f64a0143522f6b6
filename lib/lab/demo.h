#pragma once
// `relume demo`: the main job end to end on a default sample. Synthetic: a Stanford bunny with a
// known spatially varying Lambert + GGX material, one camera, fit and control lights and a chrome
// sphere, rendered by synth/, then run through the same Session API as any project: new,
// add-view, add-photo (.lp), fit, validate, export, relit renders. RTI: an RTI folder imported with
// a photometric-stereo relief, every 8th photo held out as control.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"

namespace relume::lab {

struct DemoOptions {
    std::filesystem::path out = "relume-demo";
    std::filesystem::path mesh;              // synthetic demo's mesh (the bunny by default)
    std::optional<std::filesystem::path> rti;
    int fitPhotos = 40, controlPhotos = 6;
    int width = 640, height = 480;
    model::ReflectanceModel model = model::ReflectanceModel::CosCubic;
};

struct DemoReport {
    std::filesystem::path out, project, ply;
    std::vector<std::filesystem::path> renders;
    pipeline::FitSummary fit;
    pipeline::ValidationReport validation;
    std::vector<std::string> notes;
};

// Refuses to write into an existing folder that is not an earlier demo output.
Expected<DemoReport> runDemo(const DemoOptions& options, const Job& job = Job::quiet());

}  // namespace relume::lab
