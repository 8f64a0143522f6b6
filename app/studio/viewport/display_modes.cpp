#include "viewport/display_modes.h"

#include <algorithm>
#include <cmath>

namespace relume::studio {

const char* modeName(DisplayMode m) {
    switch (m) {
    case DisplayMode::Relit: return "relit";
    case DisplayMode::CoverageGap: return "coverage";
    case DisplayMode::SampleCount: return "samples";
    case DisplayMode::VertexState: return "state";
    case DisplayMode::ControlError: return "error";
    case DisplayMode::Normals: return "normals";
    }
    return "relit";
}

const char* modeTitle(DisplayMode m) {
    switch (m) {
    case DisplayMode::Relit: return "Relit";
    case DisplayMode::CoverageGap: return "Coverage gap (degrees)";
    case DisplayMode::SampleCount: return "Sample count";
    case DisplayMode::VertexState: return "Vertex state";
    case DisplayMode::ControlError: return "Control-photo error";
    case DisplayMode::Normals: return "Normals";
    }
    return "Relit";
}

std::optional<DisplayMode> parseMode(std::string_view name) {
    for (DisplayMode m : kDisplayModes)
        if (name == modeName(m)) return m;
    return std::nullopt;
}

std::string modeNameList() {
    std::string out;
    for (DisplayMode m : kDisplayModes) out += (out.empty() ? "" : ", ") + std::string(modeName(m));
    return out;
}

Rgb gapColour(float gapDeg) {
    if (std::isnan(gapDeg)) return kNoData;
    const float t = std::clamp(gapDeg / kGapRedDeg, 0.0f, 1.0f);
    // green → yellow → red
    return t < 0.5f ? Rgb{2 * t, 0.8f, 0.1f} : Rgb{1.0f, 0.8f * (2 - 2 * t), 0.1f};
}

Rgb sampleColour(unsigned samples) {
    if (samples == 0) return kNoData;
    const float t = std::clamp(std::log(static_cast<float>(samples)) / std::log(kSamplesWhite), 0.0f, 1.0f);
    return {0.1f + 0.9f * t, 0.15f + 0.85f * t, 0.5f + 0.5f * t};
}

Rgb stateColour(fit::VertexState s) {
    switch (s) {
    case fit::VertexState::Fitted: return {0.2f, 0.75f, 0.3f};
    case fit::VertexState::UnderDetermined: return {1.0f, 0.6f, 0.1f};
    case fit::VertexState::Unobserved: return {1.0f, 0.0f, 1.0f};
    }
    return kNoData;
}

std::vector<Rgb> vertexColours(DisplayMode mode, const model::Mesh& mesh, const fit::FitResult* fit,
                               const std::vector<float>& gapDeg) {
    const std::size_t n = mesh.vertexCount();
    std::vector<Rgb> out(n, kNoData);
    const bool fitted = fit && fit->vertexCount() == n;
    for (std::size_t v = 0; v < n; ++v) {
        switch (mode) {
        case DisplayMode::Normals: {
            const auto& nrm = mesh.normals[v];
            out[v] = {0.5f + 0.5f * nrm.x(), 0.5f + 0.5f * nrm.y(), 0.5f + 0.5f * nrm.z()};
            break;
        }
        case DisplayMode::CoverageGap:
            if (gapDeg.size() == n) out[v] = gapColour(gapDeg[v]);
            break;
        case DisplayMode::SampleCount:
            if (fitted && !fit->sampleCount.empty()) out[v] = sampleColour(fit->sampleCount[v]);
            break;
        case DisplayMode::VertexState:
            if (fitted) out[v] = stateColour(fit->state[v]);
            break;
        case DisplayMode::Relit:
        case DisplayMode::ControlError: break;
        }
    }
    return out;
}

}  // namespace relume::studio
