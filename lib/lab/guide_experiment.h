#pragma once
// The paper's mini-dome experiment (issue "guided acquisition", paper 5.2): one view, a dome of
// light directions rendered as photos, 10 control photos held out. From the same 5 start lights,
// photos are added one at a time: the best-ranked remaining dome light (relume suggest's
// candidates mode, with its default measure and with the paper's θ), several random orders, and
// a uniform order (each next light the one farthest from all taken, so every prefix is an even
// subset). After each photo the project is refitted
// and the control PSNR (sRGB) measured. The real pipeline throughout: photos on disk, a project,
// projection, fit, validation.
//
// With a hand-held lamp (GuideExperimentSpec::Lamp::HandHeld, the paper's loop on site) the "dome"
// is a dense set of the directions a lamp can reach (the camera's side, above minElevationDeg, as
// are the control lights), and the guided order takes free suggestions (relume suggest without
// candidates, the coverage measure): the lamp lands at the dense direction nearest the suggestion
// turned handErrorDeg in a random direction, as a hand holds it. Random and uniform orders draw
// from the same dense set.
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "model/mesh.h"
#include "suggest/next_light.h"
#include "synth/materials.h"

namespace relume::lab {

struct GuideExperimentSpec {
    std::string name;
    const model::Mesh* mesh = nullptr;
    const synth::Material* material = nullptr;
    int domeLights = 104, controlLights = 10, startLights = 5, maxPhotos = 40, randomOrders = 5;
    int width = 320, height = 240;
    unsigned seed = 1;
    suggest::SuggestOptions suggest;  // the "suggested" order's; "suggested reflection" is the same
                                      // with SuggestMeasure::Reflection (METHOD.md's scoring)
    enum class Lamp { Dome, HandHeld } lamp = Lamp::Dome;
    // Hand-held: domeLights is the dense set's size; its lights, the control lights and the
    // suggestions' reach lie between minElevationDeg and 90° in the view's frame.
    double minElevationDeg = 10, handErrorDeg = 3;
    std::vector<int> checkpoints;  // photo counts at which the curves are measured; empty: every count
    bool allLights = true;         // also fit every dome light (GuideResult::allLightsPsnr; 0 without)
};

struct GuideCurve {
    std::string order;          // "suggested", "suggested reflection" (hand-held: "hand-held"), "random 1" …,
                                // "random median", "uniform"
    std::vector<double> psnr;   // psnr[k]: control PSNR with startLights + k photos
};

struct GuideResult {
    std::string name;
    std::string lamp = "dome";      // "dome" | "hand-held"
    std::vector<int> photos;        // the photo counts of the curves
    std::vector<GuideCurve> curves;  // suggested, suggested reflection, random 1..n, random median, uniform
    double allLightsPsnr = 0;        // every dome light
    // Fewest photos within 0.5 dB of allLightsPsnr (0: not within maxPhotos).
    int suggestedWithinHalfDb = 0, reflectionWithinHalfDb = 0, medianRandomWithinHalfDb = 0, uniformWithinHalfDb = 0;
    // Hand-held: the median angle between a suggestion and where the lamp landed, degrees.
    double medianLampOffsetDeg = 0;
    const GuideCurve& curve(const std::string& order) const;
    double psnrAt(const std::string& order, int photoCount) const;  // NaN outside the curve
};

Expected<GuideResult> runGuideExperiment(const std::filesystem::path& folder, const GuideExperimentSpec& spec,
                                         const Job& job = Job::quiet());

// The curves as CSV (photos, then one column per curve) and as a PNG plot.
Status writeGuideCsv(const std::filesystem::path& path, const GuideResult& r);
Status writeGuidePlot(const std::filesystem::path& path, const GuideResult& r);

}  // namespace relume::lab
