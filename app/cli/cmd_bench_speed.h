#pragma once
// `relume bench --only speed` (Google Benchmark): every pipeline stage (the full refit, the fit
// from moments, adding a photo, projecting one, relighting a frame, a suggestion, ...) on a
// synthetic workload at the sizes (1M vertices, 114 photos, 24 MP) or smaller with
// --quick, on the CPU and, where the stage has a GPU twin and the run a GPU, on the GPU beside it.
#include <nlohmann/json.hpp>

namespace relume::cli {

struct GlobalOptions;  // cli_common.h: the threads, the device and its memory budget

struct SpeedBenchArgs {
    bool quick = false, json = false;
};

// {"runs", "memory", "threads", "gpu"}: every run's seconds, the sample store's memory, and the
// CPU/GPU comparison (null without a GPU). Prints the runs and the comparison unless json.
nlohmann::json runSpeedBench(const SpeedBenchArgs& args, const GlobalOptions& g);

}  // namespace relume::cli
