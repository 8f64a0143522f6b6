#pragma once
// Where the GPU-capable stages run (`--device auto|gpu|cpu`). auto takes the GPU when a hardware
// GL 4.3 context exists; a software renderer (Mesa llvmpipe) is correct but slower than the CPU
// path, so auto leaves it alone; gpu takes any context (tests compare it with the CPU); cpu never
// opens one. When the GPU was asked for and cannot be had, `gpu` is an error and `auto` runs on
// the CPU and says why in `notice`.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "base/error.h"
#include "gpu/context.h"

namespace relume::pipeline {

enum class DeviceKind { Auto, Gpu, Cpu };
std::optional<DeviceKind> parseDeviceKind(std::string_view s);  // "auto" | "gpu" | "cpu"

struct ComputeDevice {
    std::unique_ptr<gpu::Context> context;  // null: the CPU
    std::string description;                // "GPU: <renderer> ..." or "CPU"
    std::string notice;                     // why not the GPU, when auto wanted it
    bool isGpu() const { return context != nullptr; }
    const char* name() const { return isGpu() ? "gpu" : "cpu"; }
};

Expected<ComputeDevice> selectDevice(DeviceKind kind);

}  // namespace relume::pipeline
