#include "fit/fitter.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"

namespace relume::fit {

namespace {

constexpr double kBinomial[7][7] = {{1, 0, 0, 0, 0, 0, 0},    {1, 1, 0, 0, 0, 0, 0},
                                    {1, 2, 1, 0, 0, 0, 0},    {1, 3, 3, 1, 0, 0, 0},
                                    {1, 4, 6, 4, 1, 0, 0},    {1, 5, 10, 10, 5, 1, 0},
                                    {1, 6, 15, 20, 15, 6, 1}};

// Σ w² u^k from Σ w² x^k with u = (x − m)/s, by the binomial expansion of (x − m)^k.
template <int N>
void shiftMoments(const double* raw, double m, double s, double* out) {
    double negM[N];
    negM[0] = 1;
    for (int k = 1; k < N; ++k) negM[k] = negM[k - 1] * -m;
    double invS = 1;
    for (int k = 0; k < N; ++k, invS /= s) {
        double acc = 0;
        for (int i = 0; i <= k; ++i) acc += kBinomial[k][i] * negM[k - i] * raw[i];
        out[k] = acc * invS;
    }
}

// LDLᵀ without pivoting: the normalised, ridged normal matrix is symmetric positive definite,
// and a pivot that collapses is exactly the signal to drop a degree.
template <int N>
bool solveFixed(const double* U, const double (*B)[4], double m, double s, const FitOptions& o,
                model::Coefficients& out) {
    double L[N][N] = {}, D[N];
    for (int j = 0; j < N; ++j) {
        double d = U[2 * j] + o.ridge * U[0];
        for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * D[k];
        D[j] = d;
        for (int i = j + 1; i < N; ++i) {
            double v = U[i + j];
            for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * D[k];
            L[i][j] = v / d;
        }
    }
    double dMax = 0, dMin = D[0];
    for (int j = 0; j < N; ++j) {
        dMax = std::max(dMax, D[j]);
        dMin = std::min(dMin, D[j]);
    }
    if (!(dMin > o.minPivot * dMax)) return false;
    // Back to x: c_i = Σ_{j ≥ i} a_j C(j, i) (−m)^{j−i} / s^j.
    const double negM[4] = {1, -m, m * m, -m * m * m};
    const double invS[4] = {1, 1 / s, 1 / (s * s), 1 / (s * s * s)};
    for (int c = 0; c < 3; ++c) {
        double a[N];
        for (int i = 0; i < N; ++i) {  // L y = b
            a[i] = B[c][i];
            for (int k = 0; k < i; ++k) a[i] -= L[i][k] * a[k];
        }
        for (int i = 0; i < N; ++i) a[i] /= D[i];
        for (int i = N - 1; i >= 0; --i)  // Lᵀ a = y / D
            for (int k = i + 1; k < N; ++k) a[i] -= L[k][i] * a[k];
        for (int i = 0; i < 4; ++i) {
            double acc = 0;
            for (int j = i; j < N; ++j) acc += a[j] * kBinomial[j][i] * negM[j - i] * invS[j];
            if (!std::isfinite(acc)) return false;
            out[c * 4 + i] = static_cast<float>(acc);
        }
    }
    return true;
}

bool solveDegree(int d, const double* U, const double (*B)[4], double m, double s,
                 const FitOptions& o, model::Coefficients& out) {
    switch (d) {
        case 3: return solveFixed<4>(U, B, m, s, o, out);
        case 2: return solveFixed<3>(U, B, m, s, o, out);
        case 1: return solveFixed<2>(U, B, m, s, o, out);
        default: return solveFixed<1>(U, B, m, s, o, out);
    }
}

}  // namespace

void FitResult::resize(model::ReflectanceModel m, std::size_t n) {
    model = m;
    domain = model::FitDomain::Linear;
    learned = nullptr;
    coefficients.resize(n);
    state.resize(n);
    degree.resize(n);
    sampleCount.resize(n);
}

void FitResult::store(std::size_t v, const VertexFit& f, std::uint32_t samples, int topLevel) {
    coefficients[v] = f.coefficients;
    degree[v] = static_cast<std::uint8_t>(std::max(f.degree, 0));
    sampleCount[v] = static_cast<std::uint16_t>(std::min<std::uint32_t>(samples, 65535));
    state[v] = vertexState(f.degree, topLevel);
}

std::size_t FitResult::count(VertexState s) const {
    return static_cast<std::size_t>(std::count(state.begin(), state.end(), s));
}

VertexFit fitVertex(const samples::VertexMoments& mo, std::uint32_t sampleCount,
                    const FitOptions& o) {
    VertexFit fit;
    const double w0 = mo.s[0];
    if (sampleCount == 0 || !(w0 > 0)) return fit;
    const double mean = mo.s[1] / w0;
    const double spread = std::sqrt(std::max(0.0, mo.s[2] / w0 - mean * mean));
    int degree = std::min(static_cast<int>(std::min<std::uint32_t>(3, sampleCount - 1)), o.maxDegree);
    while (degree > 0 && spread < o.minSpread[degree - 1]) --degree;
    const double s = degree > 0 ? spread : 1.0;
    double U[7], B[3][4];
    shiftMoments<7>(mo.s.data(), mean, s, U);
    for (int c = 0; c < 3; ++c) shiftMoments<4>(&mo.t[c * 4], mean, s, B[c]);
    for (; degree >= 0; --degree) {
        fit.coefficients.fill(0.0f);
        if (solveDegree(degree, U, B, mean, s, o, fit.coefficients)) {
            fit.degree = degree;
            return fit;
        }
    }
    fit.coefficients.fill(0.0f);
    return fit;
}

FitResult fitVertices(const samples::Moments& moments, const FitOptions& options, const Job& job) {
    FitResult r;
    fitVertices(moments, options, job, r);
    return r;
}

void fitVertices(const samples::Moments& moments, const FitOptions& options, const Job& job, FitResult& r) {
    const std::size_t n = moments.vertexCount();
    r.resize(moments.model(), n);
    parallelRanges(n, job.threads(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t v = begin; v < end; ++v) {
            const std::uint32_t count = moments.sampleCount(v);
            r.store(v, fitVertex(moments[v], count, options), count, options.maxDegree);
        }
    });
}

}  // namespace relume::fit
