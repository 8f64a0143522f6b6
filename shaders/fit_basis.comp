// The per-vertex fit of a basis model from its normal equations: the GPU twin of
// fit::fitBasisRow (lib/fit/basis_fitter.cpp), line for line and in double precision, so that
// both give the same level and coefficients. Per vertex: the packed upper triangle of G, then
// b_r, b_g, b_b (samples/normal_equations.h), and its sample count; out: the model's floats
// (uFloats a vertex) and the level fitted (−1: no sample or nothing determined).
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Rows { double rows[]; };
layout(std430, binding = 1) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 2) writeonly buffer Coefficients { float coefficients[]; };
layout(std430, binding = 3) writeonly buffer Levels { int levelsOut[]; };

const int kMax = 19;  // model::kMaxBasis

uniform uint uCount;    // vertices in this dispatch
uniform int uTerms;     // K
uniform int uStride;    // doubles a row
uniform int uFloats;    // floats a vertex written
uniform int uLuminance; // 1: one luminance function and three gains
uniform int uFirstLobe; // terms from here take the lobe ridge
uniform int uLevelCount;
uniform int uLevel0, uLevel1, uLevel2, uLevel3, uLevel4;
uniform double uBasisRidge, uLobeRidge, uMinPivot;
uniform int uMaxDegree;

// `precise` everywhere: no fused multiply-add, so that rounding follows the CPU operation by operation.
precise double S[kMax][kMax];
precise double L[kMax][kMax];
precise double D[kMax];
precise double scaleOf[kMax];
precise double a[kMax];
precise double rhs[kMax];
float result[27];

int levelSize(int level) {
    if (level == 0) return uLevel0;
    if (level == 1) return uLevel1;
    if (level == 2) return uLevel2;
    if (level == 3) return uLevel3;
    return uLevel4;
}

double gram(uint base, int i, int j) {  // G[i][j] from the packed upper triangle
    int r = min(i, j), c = max(i, j);
    return rows[base + uint(r * uTerms - r * (r - 1) / 2 + (c - r))];
}

bool factorLevel(int n) {
    for (int j = 0; j < n; ++j) {
        precise double d = S[j][j] + (j < uFirstLobe ? uBasisRidge : uLobeRidge);
        for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * D[k];
        if (!(d > uMinPivot)) return false;
        D[j] = d;
        L[j][j] = 1.0;
        for (int i = j + 1; i < n; ++i) {
            precise double v = S[i][j];
            for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * D[k];
            L[i][j] = v / d;
        }
    }
    return true;
}

void solveLevel(int n) {
    for (int i = 0; i < n; ++i) {
        a[i] = rhs[i];
        for (int k = 0; k < i; ++k) a[i] -= L[i][k] * a[k];
    }
    for (int i = 0; i < n; ++i) a[i] /= D[i];
    for (int i = n - 1; i >= 0; --i)
        for (int k = i + 1; k < n; ++k) a[i] -= L[k][i] * a[k];
}

bool finiteFloat(float f) { return !isnan(f) && !isinf(f); }

void main() {
    uint v = dispatchIndex();
    if (v >= uCount) return;
    for (int i = 0; i < uFloats; ++i) result[i] = 0.0;
    int fitted = -1;
    uint count = counts[v];
    uint base = v * uint(uStride);
    int K = uTerms;
    uint bBase = base + uint(K * (K + 1) / 2);
    if (count > 0u) {
        for (int i = 0; i < K; ++i) {
            double g = gram(base, i, i);
            scaleOf[i] = g > 1e-300lf ? 1.0 / sqrt(g) : 1.0;
        }
        for (int i = 0; i < K; ++i)
            for (int j = 0; j < K; ++j) S[i][j] = gram(base, i, j) * scaleOf[i] * scaleOf[j];
        for (int level = uMaxDegree == 0 ? 0 : uLevelCount - 1; level >= 0; --level) {
            int n = levelSize(level);
            if (n > int(count) && level > 0) continue;
            if (!factorLevel(n)) continue;
            for (int i = 0; i < uFloats; ++i) result[i] = 0.0;
            if (uLuminance == 1) {
                for (int i = 0; i < n; ++i)
                    rhs[i] = (rows[bBase + uint(i)] + rows[bBase + uint(K + i)] + rows[bBase + uint(2 * K + i)]) / 3.0 * scaleOf[i];
                solveLevel(n);
                for (int i = 0; i < n; ++i) a[i] *= scaleOf[i];
                precise double energy = 0.0;
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j) energy += a[i] * gram(base, i, j) * a[j];
                if (!(energy > 0.0)) continue;
                for (int i = 0; i < n; ++i) result[i] = float(a[i]);
                for (int c = 0; c < 3; ++c) {
                    precise double proj = 0.0;
                    for (int i = 0; i < n; ++i) proj += a[i] * rows[bBase + uint(c * K + i)];
                    result[K + c] = float(proj / energy);
                }
            } else {
                for (int c = 0; c < 3; ++c) {
                    for (int i = 0; i < n; ++i) rhs[i] = rows[bBase + uint(c * K + i)] * scaleOf[i];
                    solveLevel(n);
                    for (int i = 0; i < n; ++i) result[c * K + i] = float(a[i] * scaleOf[i]);
                }
            }
            bool finite = true;
            for (int i = 0; i < uFloats; ++i) finite = finite && finiteFloat(result[i]);
            if (!finite) continue;
            fitted = level;
            break;
        }
        if (fitted < 0)
            for (int i = 0; i < uFloats; ++i) result[i] = 0.0;
    }
    for (int i = 0; i < uFloats; ++i) coefficients[v * uint(uFloats) + uint(i)] = result[i];
    levelsOut[v] = fitted;
}
