#pragma once
// `fit --model auto` (docs/method.md "Reflectance models"): every candidate model and fit domain is
// scored by k-fold cross-validation over the fit photos (photo i of the sample store is in fold
// i mod k), never touching control photos. For each fold the candidate is fitted on the other
// folds' samples and predicts the held-out ones; the score is the mean over the photos of each
// photo's PSNR of those predictions on sRGB-encoded values (what validation reports for control
// photos). The learned model learns its basis once per fold, from the other folds' samples of
// the scored vertices (samples/basis_learning.h). Ten folds by default: each fit then misses a
// tenth of the lights, close to the final fit, so that richer models are not penalised for the
// folds' missing photos. Scoring runs on an even subset of the vertices (every s-th, at most
// `maxVertices`), which is enough to rank models and bounds the time on dense meshes (18 s for
// the 16 candidates on RealRTI item5, 107,548 vertices and 41 fit photos, 2 threads, of which
// `learned` in its two domains learns 20 bases). The best candidate becomes the project's model,
// with the record.
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "model/project.h"
#include "pipeline/session.h"

namespace relume::pipeline {

struct ModelSelectionOptions {
    int folds = 10;
    std::size_t maxVertices = 20000;
    int maxFloats = model::kMaxCoefficients;  // storage limit per vertex
    // Empty: every model in both domains.
    std::vector<std::pair<model::ReflectanceModel, model::FitDomain>> candidates;
    fit::FitOptions fit;
};

// Scores the candidates and sets the winner as the session's model (saved); returns the record.
Expected<model::ModelSelection> selectModel(Session& session, const ModelSelectionOptions& options = {},
                                            const Job& job = Job::quiet());

// The scoring alone; the project's model is as before afterwards (its photos may have been
// re-projected into the sample cache).
Expected<model::ModelSelection> scoreModels(Session& session, const ModelSelectionOptions& options = {},
                                            const Job& job = Job::quiet());

}  // namespace relume::pipeline
