// The per-vertex fit of the reflectance polynomial from its moments: the GPU twin of
// fit::fitVertex (lib/fit/fitter.cpp), line for line and in double precision, so that both give
// the same degree and coefficients. Per vertex: 19 moments s[0..6], t[r0..r3 g0..g3 b0..b3], its
// sample count; out: 12 coefficients (r, g, b × c0..c3, in x) and the degree (−1: no sample).
layout(local_size_x = 64) in;

#include "common.glsl"

layout(std430, binding = 0) readonly buffer Moments { double moments[]; };
layout(std430, binding = 1) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 2) writeonly buffer Coefficients { float coefficients[]; };
layout(std430, binding = 3) writeonly buffer Degrees { int degrees[]; };

uniform uint uCount;        // vertices in this dispatch
uniform double uMinSpread1, uMinSpread2, uMinSpread3;
uniform double uRidge;
uniform double uMinPivot;
uniform int uMaxDegree;

const double kBinomial[7][7] = double[7][7](
    double[7](1, 0, 0, 0, 0, 0, 0), double[7](1, 1, 0, 0, 0, 0, 0), double[7](1, 2, 1, 0, 0, 0, 0),
    double[7](1, 3, 3, 1, 0, 0, 0), double[7](1, 4, 6, 4, 1, 0, 0), double[7](1, 5, 10, 10, 5, 1, 0),
    double[7](1, 6, 15, 20, 15, 6, 1));

// `precise` everywhere: no fused multiply-add, so that rounding follows the CPU twin operation by
// operation (an ill-conditioned vertex amplifies any difference).
precise double U[7];
precise double B[3][4];
float result[12];

// Σ w² u^k from Σ w² x^k, u = (x − m)/s, for k < n; raw starts at moments[base].
void shiftMoments(uint base, int n, double m, double s, out precise double shifted[7]) {
    precise double negM[7];
    negM[0] = 1.0;
    for (int k = 1; k < 7; ++k) negM[k] = negM[k - 1] * -m;
    precise double invS = 1.0;
    for (int k = 0; k < 7; ++k) {
        shifted[k] = 0.0;
        if (k >= n) continue;
        precise double acc = 0.0;
        for (int i = 0; i <= k; ++i) acc += kBinomial[k][i] * negM[k - i] * moments[base + uint(i)];
        shifted[k] = acc * invS;
        invS /= s;
    }
}

// LDLᵀ of the n × n Hankel matrix U[i + j] with the ridge; false when a pivot collapses.
bool solveFixed(int n, double m, double s) {
    precise double L[4][4];
    precise double D[4];
    for (int i = 0; i < 4; ++i) {
        D[i] = 0.0;
        for (int j = 0; j < 4; ++j) L[i][j] = 0.0;
    }
    for (int j = 0; j < n; ++j) {
        precise double d = U[2 * j] + uRidge * U[0];
        for (int k = 0; k < j; ++k) d -= L[j][k] * L[j][k] * D[k];
        D[j] = d;
        for (int i = j + 1; i < n; ++i) {
            precise double v = U[i + j];
            for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k] * D[k];
            L[i][j] = v / d;
        }
    }
    precise double dMax = 0.0, dMin = D[0];
    for (int j = 0; j < n; ++j) {
        dMax = max(dMax, D[j]);
        dMin = min(dMin, D[j]);
    }
    if (!(dMin > uMinPivot * dMax)) return false;
    const double negM[4] = double[4](1.0, -m, m * m, -m * m * m);
    const double invS[4] = double[4](1.0, 1.0 / s, 1.0 / (s * s), 1.0 / (s * s * s));
    for (int c = 0; c < 3; ++c) {
        precise double a[4];
        for (int i = 0; i < 4; ++i) a[i] = 0.0;
        for (int i = 0; i < n; ++i) {
            a[i] = B[c][i];
            for (int k = 0; k < i; ++k) a[i] -= L[i][k] * a[k];
        }
        for (int i = 0; i < n; ++i) a[i] /= D[i];
        for (int i = n - 1; i >= 0; --i)
            for (int k = i + 1; k < n; ++k) a[i] -= L[k][i] * a[k];
        for (int i = 0; i < 4; ++i) {
            precise double acc = 0.0;
            for (int j = i; j < n; ++j) acc += a[j] * kBinomial[j][i] * negM[j - i] * invS[j];
            if (isnan(acc) || isinf(acc)) return false;
            result[c * 4 + i] = float(acc);
        }
    }
    return true;
}

void main() {
    const uint v = dispatchIndex();
    if (v >= uCount) return;
    const uint base = v * 19u;
    for (int i = 0; i < 12; ++i) result[i] = 0.0;
    int degree = -1;
    const uint count = counts[v];
    const double w0 = moments[base];
    if (count > 0u && w0 > 0.0) {
        const double mean = moments[base + 1u] / w0;
        const double spread = sqrt(max(0.0, moments[base + 2u] / w0 - mean * mean));
        int d = min(int(min(3u, count - 1u)), uMaxDegree);
        const double minSpread[3] = double[3](uMinSpread1, uMinSpread2, uMinSpread3);
        while (d > 0 && spread < minSpread[d - 1]) --d;
        const double s = d > 0 ? spread : 1.0;
        shiftMoments(base, 7, mean, s, U);
        for (int c = 0; c < 3; ++c) {
            precise double shifted[7];
            shiftMoments(base + 7u + uint(c * 4), 4, mean, s, shifted);
            for (int k = 0; k < 4; ++k) B[c][k] = shifted[k];
        }
        for (; d >= 0; --d) {
            for (int i = 0; i < 12; ++i) result[i] = 0.0;
            if (solveFixed(d + 1, mean, s)) {
                degree = d;
                break;
            }
        }
        if (degree < 0)
            for (int i = 0; i < 12; ++i) result[i] = 0.0;
    }
    for (int i = 0; i < 12; ++i) coefficients[v * 12u + uint(i)] = result[i];
    degrees[v] = degree;
}
