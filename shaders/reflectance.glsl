// The reflectance models in GLSL: the twin of lib/model/reflectance.cpp and tangent_frame.h, for
// the GPU renderer (and the studio later). Model ids follow model::ReflectanceModel: 0 cubic,
// 1 cos-cubic, 2 ptm, 3 hsh1, 4 hsh2, 5 hsh1-spec, 6 lum-hsh3, 7 learned. Up to 19 basis values.
// A shader that renders the learned model defines RELUME_LEARNED_BASIS and, before including
// this file, the buffer `learned` (model::LearnedBasis::values) and `int learnedGrid()`,
// `int learnedTerms()`.
const int kMaxBasis = 19;

// model::tangentFrame: Frisvad's frame in the world's (x, −y, −z) frame; rows T, B, N.
mat3 tangentFrame(vec3 n) {
    const float mx = n.x, my = -n.y, mz = -n.z;
    if (mz < -0.9999999) return mat3(vec3(0.0, 1.0, 0.0), vec3(-1.0, 0.0, 0.0), n);
    const float a = 1.0 / (1.0 + mz);
    const float b = -mx * my * a;
    return mat3(vec3(1.0 - mx * mx * a, -b, mx), vec3(b, -(1.0 - my * my * a), my), n);
}

// Hemispherical harmonics of order ≤ 3 (Gautron et al. 2004) with reduced associated Legendre
// polynomials, in double precision as on the CPU.
void hemisphericalHarmonics(int order, float u, float v, float wIn, inout float phi[kMaxBasis], int first) {
    const float w = clamp(wIn, 0.0, 1.0);
    const double t = 2.0LF * double(w) - 1.0LF, q = sqrt(double(w) / (1.0LF + double(w)));
    double re[4] = double[4](1.0LF, 0.0LF, 0.0LF, 0.0LF), im[4] = double[4](0.0LF, 0.0LF, 0.0LF, 0.0LF);
    double qm[4] = double[4](1.0LF, 0.0LF, 0.0LF, 0.0LF);
    for (int m = 1; m <= order; ++m) {
        re[m] = re[m - 1] * double(u) - im[m - 1] * double(v);
        im[m] = re[m - 1] * double(v) + im[m - 1] * double(u);
        qm[m] = qm[m - 1] * 2.0LF * q;
    }
    double p[4][4];
    for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 4; ++k) p[i][k] = 0.0LF;
    double pmm = 1.0LF;
    for (int m = 0; m <= order; ++m) {
        if (m > 0) pmm *= -(2.0LF * double(m) - 1.0LF);
        p[m][m] = pmm;
        if (m + 1 <= order) p[m + 1][m] = t * (2.0LF * double(m) + 1.0LF) * pmm;
        for (int l = m + 2; l <= order; ++l)
            p[l][m] = ((2.0LF * double(l) - 1.0LF) * t * p[l - 1][m] - (double(l + m) - 1.0LF) * p[l - 2][m]) / double(l - m);
    }
    int j = first;
    for (int l = 0; l <= order; ++l)
        for (int m = -l; m <= l; ++m) {
            const int a = abs(m);
            double ratio = 1.0LF;
            for (int k = l - a + 1; k <= l + a; ++k) ratio /= double(k);
            const double norm = sqrt((2.0LF * double(l) + 1.0LF) * ratio / (2.0LF * 3.14159265358979323846LF));
            const double angular = m == 0 ? 1.0LF : 1.41421356237309504880LF * (m > 0 ? re[a] : im[a]);
            phi[j++] = float(norm * p[l][a] * qm[a] * angular);
        }
}

void specularLobes(float x, inout float phi[kMaxBasis], int first) {
    const float c = max(x, 0.0);
    const float c2 = c * c, c4 = c2 * c2, c8 = c4 * c4, c16 = c8 * c8, c32 = c16 * c16, c64 = c32 * c32;
    phi[first] = c8;
    phi[first + 1] = c32;
    phi[first + 2] = c64 * c64;
}

#ifdef RELUME_LEARNED_BASIS
// model::octahedralCell and LearnedBasis::evaluate.
void learnedBasis(vec3 local, inout float phi[kMaxBasis]) {
    const int grid = learnedGrid();
    const float w = max(local.z, 0.0);
    const float norm = abs(local.x) + abs(local.y) + w;
    const float a = norm > 0.0 ? local.x / norm : 1.0, b = norm > 0.0 ? local.y / norm : 0.0;
    const float last = float(grid - 1);
    const float fs = (clamp(a + b, -1.0, 1.0) + 1.0) * 0.5 * last;
    const float ft = (clamp(a - b, -1.0, 1.0) + 1.0) * 0.5 * last;
    const int i = min(int(fs), grid - 2), j = min(int(ft), grid - 2);
    const float di = fs - float(i), dj = ft - float(j);
    const int n = j * grid + i, plane = grid * grid;
    for (int k = 0; k < learnedTerms(); ++k) {
        const int o = k * plane + n;
        phi[k] = (1.0 - di) * (1.0 - dj) * learned[o] + di * (1.0 - dj) * learned[o + 1] +
                 (1.0 - di) * dj * learned[o + grid] + di * dj * learned[o + grid + 1];
    }
}
#endif

// model::evaluateBasis: (u, v, w) the light in the vertex's frame, x = R·E, nl = N·L.
void evaluateBasis(int model, vec3 local, float x, float nl, bool unshadowed, out float phi[kMaxBasis]) {
    for (int i = 0; i < kMaxBasis; ++i) phi[i] = 0.0;
    if (model <= 1) {
        const float w = model == 0 || unshadowed ? 1.0 : max(nl, 0.0);
        phi[0] = w;
        phi[1] = w * x;
        phi[2] = phi[1] * x;
        phi[3] = phi[2] * x;
    } else if (model == 2) {
        phi[0] = 1.0;
        phi[1] = local.x;
        phi[2] = local.y;
        phi[3] = local.x * local.x;
        phi[4] = local.x * local.y;
        phi[5] = local.y * local.y;
    } else if (model == 3 || model == 4) {
        hemisphericalHarmonics(model == 3 ? 1 : 2, local.x, local.y, local.z, phi, 0);
    } else if (model == 5) {
        hemisphericalHarmonics(1, local.x, local.y, local.z, phi, 0);
        specularLobes(x, phi, 4);
    } else if (model == 6) {
        hemisphericalHarmonics(3, local.x, local.y, local.z, phi, 0);
        specularLobes(x, phi, 16);
    } else {
#ifdef RELUME_LEARNED_BASIS
        learnedBasis(local, phi);
#endif
    }
}

float srgbToLinear(float s) { return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4); }
