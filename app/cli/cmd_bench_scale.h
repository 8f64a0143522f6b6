#pragma once
// `relume bench --only scale`: the GPU engine out of core (issue: GPU engine). A full refit
// (moments from the sample store, then the per-vertex fit) of 10,000,000 vertices × 200 photos with
// every sample kept, on the GPU within the memory budget by vertex chunks, beside the same refit on
// the CPU; reports the chunks, both times and the largest coefficient difference on a sample of
// vertices. Needs a GPU (--device gpu, or auto with a hardware GPU) and about 16 GB of memory;
// --quick runs 1,000,000 × 40.
#include <nlohmann/json.hpp>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"

namespace relume::cli {

struct ScaleBenchArgs {
    bool quick = false, json = false;
    std::size_t memoryBudget = 0;  // bytes; 0: the driver's default
};

Expected<nlohmann::json> runScaleBench(const ScaleBenchArgs& args, gpu::Context& context, const Job& job);

}  // namespace relume::cli
