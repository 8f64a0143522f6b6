#pragma once
// The per-vertex least-squares fit of the reflectance model from the moments (METHOD.md "The
// model and the fit"). Solved in a centred, scaled variable u = (x − m)/s (m, s: the weighted
// mean and spread of the vertex's x) so that the 4×4 normal equations stay well conditioned, with a
// tiny ridge, then converted back to coefficients in x. The degree falls back (3 → 2 → 1 → 0)
// when the samples do not determine it: too few samples, too small a spread of x, or a vanishing
// pivot. States:
//   unobserved        no sample; coefficients are zero and renderers show a warning colour
//   under-determined  samples, but only a lower-degree polynomial was determined (stored as such)
//   fitted            the full cubic was determined
#include <cstdint>
#include <memory>
#include <vector>

#include "base/job.h"
#include "model/reflectance.h"
#include "samples/moments.h"

namespace relume::fit {

enum class VertexState : std::uint8_t { Unobserved = 0, UnderDetermined = 1, Fitted = 2 };

struct FitOptions {
    // Smallest spread (weighted standard deviation of x) that determines each degree 1, 2, 3.
    double minSpread[3] = {0.005, 0.015, 0.03};
    double ridge = 1e-9;     // added to the normalised normal matrix's diagonal (its scale is 1)
    double minPivot = 1e-8;  // smallest LDLᵀ pivot relative to the largest before degree falls
    int maxDegree = 3;       // 0 gives the per-vertex mean colour (a baseline for comparisons)
    // The other models (fit/basis_fitter.h), on the unit-diagonal system: ridge, smallest pivot.
    double basisRidge = 1e-9;
    double lobeRidge = 1e-3;  // on the specular lobe terms (ModelInfo::firstLobe)
    double basisMinPivot = 1e-5;
};

struct VertexFit {
    model::Coefficients coefficients{};
    int degree = -1;  // -1: no samples
};

struct FitResult {
    model::ReflectanceModel model = model::ReflectanceModel::CosCubic;
    model::FitDomain domain = model::FitDomain::Linear;
    std::vector<model::Coefficients> coefficients;
    std::vector<VertexState> state;
    std::vector<std::uint8_t> degree;  // polynomial degree, or the level fitted (ModelInfo::levels)
    std::vector<std::uint16_t> sampleCount;  // measured + borrowed; saturates at 65535
    // Of those, the samples borrowed from neighbours (samples/propagation.h); empty: none.
    std::vector<std::uint16_t> borrowed;
    // The learned model's basis (the equations'), which evaluating the coefficients needs.
    std::shared_ptr<const model::LearnedBasis> learned;

    std::size_t count(VertexState s) const;
    // Sized for n vertices of the model; storage is reused, contents are left to the caller.
    void resize(model::ReflectanceModel m, std::size_t n);
    // Vertex v's fit from `samples` samples, when the model's full level is `topLevel`.
    void store(std::size_t v, const VertexFit& f, std::uint32_t samples, int topLevel);
    std::size_t vertexCount() const { return state.size(); }
};

// The state of a vertex fitted to `degree` (−1: no sample) when the model's full degree is maxDegree.
inline VertexState vertexState(int degree, int maxDegree) {
    return degree < 0 ? VertexState::Unobserved : degree < maxDegree ? VertexState::UnderDetermined : VertexState::Fitted;
}

VertexFit fitVertex(const samples::VertexMoments& m, std::uint32_t sampleCount,
                    const FitOptions& options = {});

FitResult fitVertices(const samples::Moments& moments, const FitOptions& options = {},
                      const Job& job = Job::quiet());
// The same into `out`, reusing its storage (the refit after each photo of a session).
void fitVertices(const samples::Moments& moments, const FitOptions& options, const Job& job,
                 FitResult& out);

}  // namespace relume::fit
