#include "pipeline/compute_device.h"

namespace relume::pipeline {

std::optional<DeviceKind> parseDeviceKind(std::string_view s) {
    if (s == "auto") return DeviceKind::Auto;
    if (s == "gpu") return DeviceKind::Gpu;
    if (s == "cpu") return DeviceKind::Cpu;
    return std::nullopt;
}

Expected<ComputeDevice> selectDevice(DeviceKind kind) {
    ComputeDevice d;
    d.description = "CPU";
    if (kind == DeviceKind::Cpu) return d;
    auto context = gpu::createHeadlessContext();
    if (!context) {
        if (kind == DeviceKind::Gpu) return fail(ErrorCode::GpuUnavailable, context.error().message);
        d.notice = context.error().message + "; computing on the CPU";
        return d;
    }
    if (kind == DeviceKind::Auto && (*context)->info().software) {
        d.notice = "only a software GL renderer (" + (*context)->info().renderer +
                   ") is available, slower than the CPU path; computing on the CPU (the GPU can be asked for)";
        return d;
    }
    d.description = "GPU: " + (*context)->info().describe();
    d.context = std::move(*context);
    return d;
}

}  // namespace relume::pipeline
