#include "fit/basis_fitter.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"

namespace relume::fit {

namespace {

constexpr int kMax = model::kMaxBasis;

// LDLᵀ of the leading n×n block of the scaled matrix S (ridge on the diagonal). False when a
// pivot falls below minPivot: the samples do not determine this many terms.
bool factor(const double (*S)[kMax], int n, const double* ridge, double minPivot, double (*L)[kMax], double* D) {
    for (int j = 0; j < n; ++j) {
        double d = S[j][j] + ridge[j];
        for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * D[k];
        if (!(d > minPivot)) return false;
        D[j] = d;
        L[j][j] = 1.0;
        for (int i = j + 1; i < n; ++i) {
            double v = S[i][j];
            for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * D[k];
            L[i][j] = v / d;
        }
    }
    return true;
}

void solve(const double (*L)[kMax], const double* D, int n, const double* rhs, double* a) {
    for (int i = 0; i < n; ++i) {
        a[i] = rhs[i];
        for (int k = 0; k < i; ++k) a[i] -= L[i][k] * a[k];
    }
    for (int i = 0; i < n; ++i) a[i] /= D[i];
    for (int i = n - 1; i >= 0; --i)
        for (int k = i + 1; k < n; ++k) a[i] -= L[k][i] * a[k];
}

}  // namespace

VertexFit fitBasisVertex(const samples::NormalEquations& eq, std::size_t v, const FitOptions& o) {
    return fitBasisRow(eq.model(), eq.row(v), eq.sampleCount(v), o);
}

VertexFit fitBasisRow(model::ReflectanceModel model, const double* row, std::uint32_t count, const FitOptions& o) {
    VertexFit fit;
    if (count == 0) return fit;
    const model::ModelInfo& info = model::modelInfo(model);
    const int K = info.terms;
    double G[kMax][kMax];
    for (int i = 0, p = 0; i < K; ++i)
        for (int j = i; j < K; ++j, ++p) G[i][j] = G[j][i] = row[p];
    const double* b = row + K * (K + 1) / 2;
    // Jacobi scaling; a basis function that is zero on every sample scales by 1 and fails the
    // pivot test.
    double scale[kMax], S[kMax][kMax];
    for (int i = 0; i < K; ++i) scale[i] = G[i][i] > 1e-300 ? 1.0 / std::sqrt(G[i][i]) : 1.0;
    for (int i = 0; i < K; ++i)
        for (int j = 0; j < K; ++j) S[i][j] = G[i][j] * scale[i] * scale[j];

    double L[kMax][kMax], D[kMax], ridge[kMax];
    for (int i = 0; i < K; ++i) ridge[i] = i < info.firstLobe ? o.basisRidge : o.lobeRidge;
    const int levels = static_cast<int>(info.levels.size());
    for (int level = o.maxDegree == 0 ? 0 : levels - 1; level >= 0; --level) {
        const int n = info.levels[level];
        if (n > static_cast<int>(count) && level > 0) continue;
        if (!factor(S, n, ridge, o.basisMinPivot, L, D)) continue;
        fit.coefficients.fill(0.0f);
        double a[kMax], rhs[kMax];
        if (info.luminance) {
            for (int i = 0; i < n; ++i) rhs[i] = (b[i] + b[K + i] + b[2 * K + i]) / 3.0 * scale[i];
            solve(L, D, n, rhs, a);
            for (int i = 0; i < n; ++i) a[i] *= scale[i];  // back to the unscaled basis
            double energy = 0;  // aᵀ G a
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) energy += a[i] * G[i][j] * a[j];
            if (!(energy > 0)) continue;
            for (int i = 0; i < n; ++i) fit.coefficients[i] = static_cast<float>(a[i]);
            for (int c = 0; c < 3; ++c) {
                double proj = 0;
                for (int i = 0; i < n; ++i) proj += a[i] * b[c * K + i];
                fit.coefficients[K + c] = static_cast<float>(proj / energy);
            }
        } else {
            for (int c = 0; c < 3; ++c) {
                for (int i = 0; i < n; ++i) rhs[i] = b[c * K + i] * scale[i];
                solve(L, D, n, rhs, a);
                for (int i = 0; i < n; ++i) fit.coefficients[c * K + i] = static_cast<float>(a[i] * scale[i]);
            }
        }
        bool finite = true;
        for (float c : fit.coefficients) finite = finite && std::isfinite(c);
        if (!finite) continue;
        fit.degree = level;
        return fit;
    }
    fit.coefficients.fill(0.0f);
    return fit;
}

void fitVertices(const samples::NormalEquations& eq, const FitOptions& options, const Job& job, FitResult& r) {
    const std::size_t n = eq.vertexCount();
    r.resize(eq.model(), n);
    r.domain = eq.domain();
    r.learned = eq.learnedBasis();
    const int top = options.maxDegree == 0 ? 0 : static_cast<int>(model::modelInfo(eq.model()).levels.size()) - 1;
    parallelRanges(n, job.threads(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t v = begin; v < end; ++v) {
            r.store(v, fitBasisVertex(eq, v, options), eq.sampleCount(v), top);
        }
    });
}

FitResult fitVertices(const samples::NormalEquations& eq, const FitOptions& options, const Job& job) {
    FitResult r;
    fitVertices(eq, options, job, r);
    return r;
}

}  // namespace relume::fit
