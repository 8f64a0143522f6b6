#pragma once
// Learning the `learned` model's light functions (model/learned_basis.h) from samples.
// 1. For each of an even subset of the vertices with enough samples, and each colour channel,
//    the vertex's light function is estimated on the G × G octahedral grid: the grid values g
//    minimise Σ_i (bilinear(g, L_i) − y_i)² + μ Σ (first differences of g)² + ν Σ (second
//    differences of g)² (the membrane and thin-plate energies over the grid; in units of one
//    sample's squared error): a fit that follows the samples where lights are dense, stays smooth
//    between them and continues linearly, not flat, past the outermost lights. Without the
//    curvature term the functions level off beyond the lamp's lowest ring, and the held-out
//    lights there (cross-validation, pipeline/model_selection.h) are predicted 1-2 dB worse.
// 2. The basis is the leading eigenvectors of Σ g gᵀ over those vertices and channels (principal
//    components without centring, so the first is close to the mean light function), scaled to
//    an RMS of 1 over the grid, each with a positive sum.
// The vertices' samples are what the model is fitted on: every sample the camera sees, shadowed
// or not, in the fit domain. Deterministic for the same samples.
#include <vector>

#include "model/learned_basis.h"
#include "model/mesh.h"
#include "model/reflectance.h"
#include "samples/sample_store.h"

namespace relume::samples {

struct LightSample {
    float u, v, w;  // the light in the vertex's local frame
    float y[3];     // the colour in the fit domain
};

struct BasisLearningOptions {
    int grid = 16;
    int terms = 9;             // model::modelInfo(Learned).terms
    // μ and ν, chosen on the RealRTI sets (docs/method.md "Reflectance models"): 16 × 16 nodes with
    // μ = 0.01, ν = 0.05 beat 24 × 24 and μ = 0.05 alone, by control and held-out PSNR.
    double smoothness = 0.01;  // μ
    double curvature = 0.05;   // ν
    std::size_t maxVertices = 4000;
    int minSamples = 9;        // vertices with fewer samples do not teach the basis (see below)
};

// From the samples of each vertex; vertices with fewer than minSamples are skipped (unless none
// has that many: then those with the most teach). Invalid (model::LearnedBasis::valid() false)
// only without any sample.
model::LearnedBasis learnBasis(const std::vector<std::vector<LightSample>>& vertices,
                               const BasisLearningOptions& options = {}, int threads = 1);

// From the store: the samples of an even subset of the mesh's vertices, in `domain`.
model::LearnedBasis learnBasis(const model::Mesh& mesh, const SampleStore& store, model::FitDomain domain,
                               const BasisLearningOptions& options = {}, int threads = 1);

}  // namespace relume::samples
