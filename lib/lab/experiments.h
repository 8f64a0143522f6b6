#pragma once
// Accuracy experiments on synthetic scenes and real RTI sets, shared by `relume bench` (which
// reports them) and the tests (which hold them to thresholds). Each runs the real pipeline:
// photos on disk, a project, fit, validation against control photos.
#include <filesystem>
#include <string>

#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "model/mesh.h"
#include "model/reflectance.h"
#include "synth/acquisition.h"
#include "synth/materials.h"

namespace relume::lab {

struct ExperimentResult {
    std::string name;
    model::ReflectanceModel model;
    int maxDegree = 3;
    std::size_t fitPhotos = 0, controlPhotos = 0, vertices = 0;
    std::size_t fitted = 0, underDetermined = 0, unobserved = 0;
    model::FitDomain domain = model::FitDomain::Linear;
    bool automatic = false;  // the model was chosen by `auto`
    double meanPsnrSrgb = 0, meanPsnrLinear = 0;
    // Only for materials that are exactly a model: largest |fitted − true| coefficient over the
    // fitted vertices, and the number of fitted vertices compared.
    double maxCoefficientError = -1;
};

// Renders the acquisition into `folder`/acquisition,
// builds `folder`/NAME.relume and fits with each call's model and degree.
struct SyntheticExperiment {
    std::string name;
    const model::Mesh* mesh;
    const synth::Material* material;
    synth::AcquisitionSpec spec;
    bool autoModel = false;  // `fit --model auto` before the fit (the call's model is the start)
    bool propagate = true;   // sample propagation (the project's default)
};

Expected<ExperimentResult> runSyntheticExperiment(const std::filesystem::path& folder,
                                                  const SyntheticExperiment& experiment,
                                                  model::ReflectanceModel model,
                                                  const fit::FitOptions& fitOptions = {},
                                                  const Job& job = Job::quiet());

// Imports the RTI folder (relief by photometric stereo), holds out every `controlEvery`-th photo
// and reports the control PSNR of each model.
Expected<ExperimentResult> runRtiExperiment(const std::filesystem::path& folder,
                                            const std::filesystem::path& rtiFolder,
                                            model::ReflectanceModel model, int controlEvery = 8,
                                            const fit::FitOptions& fitOptions = {},
                                            const Job& job = Job::quiet());

// View dependence (issue: reflectance models): the same object photographed from two viewpoints.
// One project fits both views' photos; one project per view fits that view alone; each chooses
// its model with `auto`. Reported: each view's control PSNR under the joint fit and alone.
struct TwoViewResult {
    model::ReflectanceModel jointModel, aloneModel[2];
    model::FitDomain jointDomain, aloneDomain[2];
    double joint[2] = {0, 0}, alone[2] = {0, 0};  // mean control PSNR (sRGB) per view
};

Expected<TwoViewResult> runTwoViewExperiment(const std::filesystem::path& folder, const model::Mesh& mesh,
                                            const synth::Material& material, const synth::AcquisitionSpec& first,
                                            const synth::AcquisitionSpec& second, const Job& job = Job::quiet());

// Sample propagation (issue: guided acquisition): one view of a scene with folds, fitted without
// and with propagation from the same photos. Fitted shares count the view's seen vertices. Control
// PSNR (sRGB) on the pixels each fit models (what `relume validate` reports; propagation models
// more pixels, many of them the hardest, in folds) and on the pixels both fits model (the same
// pixels for both: does borrowing harm what was already modelled?).
struct PropagationSide {
    std::size_t seen = 0, fitted = 0, unobserved = 0;
    double psnrModelled = 0, psnrCommon = 0;
};
struct PropagationResult {
    PropagationSide without, with;
    std::size_t receivers = 0, samples = 0;
    int iterations = 0;
};

// The acquisition of the propagation experiment: low lights and a modest photo count leave the
// folds short of samples, as on site (quick: 12 fit photos at 320 × 240; else 20 at 640 × 480).
synth::AcquisitionSpec propagationAcquisition(bool quick);

Expected<PropagationResult> runPropagationExperiment(const std::filesystem::path& folder, const model::Mesh& mesh,
                                                     const synth::Material& material,
                                                     const synth::AcquisitionSpec& spec,
                                                     model::ReflectanceModel model = model::ReflectanceModel::CosCubic,
                                                     const Job& job = Job::quiet());

}  // namespace relume::lab
