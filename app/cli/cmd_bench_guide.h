#pragma once
// `relume bench --only guide`: the paper's mini-dome experiment and its hand-held loop
// (lab/guide_experiment.h) on the bunny and the dragon, with the control PSNR curves printed
// and written as CSV and PNG.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "base/error.h"
#include "base/job.h"

namespace relume::cli {

struct GuideBenchArgs {
    bool quick = false, json = false;
    std::string scene;               // "bunny" | "dragon" | "" (both)
    std::filesystem::path out;       // CSV and PNG go here
    std::filesystem::path work;      // the experiments' projects
    std::filesystem::path data;      // the shared data folder
    int maxPhotos = 0;               // guide: photos per order (0: the experiment's default, 40)
    std::string lamp;                // guide: "dome" | "hand" (a hand-held lamp) | "" (both)
};

Expected<nlohmann::json> runGuideBench(const GuideBenchArgs& args, const Job& job);

// `relume bench --only propagation`: each scene fitted without and with sample propagation
// (lab/experiments.h runPropagationExperiment, on its propagationAcquisition).
Expected<nlohmann::json> runPropagationBench(const GuideBenchArgs& args, const Job& job);

}  // namespace relume::cli
