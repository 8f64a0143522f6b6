#pragma once
// `relume bench --only rti`: every reflectance model, in both fit domains, and `auto` on the real
// RTI sets under the RTI tools' protocol (lab/rti_protocol.h), printed as a table.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"

namespace relume::cli {

struct RtiBenchArgs {
    bool quick = false, json = false;
    std::vector<std::string> items;  // empty: all eight (item3 alone with --quick)
    std::filesystem::path work;      // the experiments' projects
    std::filesystem::path data;      // the shared data folder
};

Expected<nlohmann::json> runRtiBench(const RtiBenchArgs& args, const Job& job);

}  // namespace relume::cli
