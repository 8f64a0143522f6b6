#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"

namespace relume::cli {

struct AlignBenchArgs {
    bool quick = false, json = false;
    int starts = 0;           // 0: 20 (3 with --quick)
    std::vector<int> photos;  // sceaux photo indices; empty: all (photo 0 with --quick)
    std::string scene;        // "synthetic" or "sceaux"; empty: both
    std::string region;       // MI region; empty: frame for the synthetic object, overlap for sceaux
    std::string against;      // sceaux: "geometry", "photos" or "both" (empty: both)
    std::filesystem::path dataDir;
    gpu::Context* gpu = nullptr;  // renders rasterise there when given
};

Expected<nlohmann::json> runAlignmentBench(const AlignBenchArgs& args, const Job& job);

}  // namespace relume::cli
