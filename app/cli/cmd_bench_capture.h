#pragma once
// `relume bench --only capture`: a shot on disk to the updated render at 1M vertices (24-megapixel
// JPEG, and a camera RAW with --raw), stage by stage; the download rate and trigger-to-registered
// time of the camera connected, if any (scripts/bench-capture: the virtual one).
#include <filesystem>
#include <nlohmann/json.hpp>

#include "base/error.h"

namespace relume::cli {

struct GlobalOptions;

struct CaptureBenchArgs {
    bool quick = false, json = false;
    std::filesystem::path raw;   // a camera RAW file; empty: the RAW figures are skipped
    std::filesystem::path work;  // temporary projects go under it
};

Expected<nlohmann::json> runCaptureBench(const CaptureBenchArgs& args, const GlobalOptions& g);

}  // namespace relume::cli
