#pragma once
// What the viewport can show, and the per-vertex colours of the modes other than the relit model
// (sRGB-encoded, 0..1). The legend of each mode is in the studio's help page.
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/snapshots.h"

namespace relume::studio {

enum class DisplayMode { Relit, CoverageGap, SampleCount, VertexState, ControlError, Normals };

inline constexpr std::array kDisplayModes = {DisplayMode::Relit,       DisplayMode::CoverageGap,
                                             DisplayMode::SampleCount, DisplayMode::VertexState,
                                             DisplayMode::ControlError, DisplayMode::Normals};

// "relit", "coverage", "samples", "state", "error", "normals": the --mode names.
const char* modeName(DisplayMode m);
// For menus: "Relit", "Coverage gap (degrees)" ...
const char* modeTitle(DisplayMode m);
std::optional<DisplayMode> parseMode(std::string_view name);
// "relit, coverage, samples, state, error, normals"
std::string modeNameList();

// Coverage gap: 0° green, kGapRedDeg and beyond red, through yellow; faces away: grey.
inline constexpr float kGapRedDeg = 45.0f;
// Sample count: dark blue for one sample to white at kSamplesWhite and more (log scale); none: grey.
inline constexpr float kSamplesWhite = 64.0f;

using Rgb = std::array<float, 3>;
inline constexpr Rgb kNoData{0.35f, 0.35f, 0.35f};
Rgb gapColour(float gapDeg);
Rgb sampleColour(unsigned samples);
Rgb stateColour(fit::VertexState s);  // fitted green, under-determined orange, unobserved magenta

// One colour per vertex for `mode` (not Relit or ControlError, which are images): from the fit,
// the mesh's normals, or `gapDeg` (coverage; empty: grey until the worker has measured it).
std::vector<Rgb> vertexColours(DisplayMode mode, const model::Mesh& mesh, const fit::FitResult* fit,
                               const std::vector<float>& gapDeg);

}  // namespace relume::studio
