#pragma once
// The per-vertex least-squares fit of any linear reflectance model from its normal equations
// (samples/normal_equations.h). The system is scaled to a unit diagonal (Jacobi), so the ridge and
// the pivot test mean the same for every basis (the specular lobe terms get a larger ridge); then LDLᵀ on the largest nested level (model
// ModelInfo::levels) that the vertex's samples determine: at least as many samples as terms, and
// no pivot below `basisMinPivot`. A vertex fitted on a lower level is under-determined; its
// remaining coefficients are zero. Luminance models fit the luminance function to the mean of
// the three channels, then each channel's gain k_c = aᵀb_c / aᵀGa (the same normal equations).
#include "base/job.h"
#include "fit/fitter.h"
#include "samples/normal_equations.h"

namespace relume::fit {

// One vertex's row (samples/normal_equations.h layout) of `model` from `sampleCount` samples:
// coefficients and the level fitted (−1: no samples or nothing determined).
VertexFit fitBasisRow(model::ReflectanceModel model, const double* row, std::uint32_t sampleCount,
                      const FitOptions& options = {});
// Vertex v of `eq`.
VertexFit fitBasisVertex(const samples::NormalEquations& eq, std::size_t v, const FitOptions& options = {});

void fitVertices(const samples::NormalEquations& eq, const FitOptions& options, const Job& job, FitResult& out);
FitResult fitVertices(const samples::NormalEquations& eq, const FitOptions& options = {},
                      const Job& job = Job::quiet());

}  // namespace relume::fit
