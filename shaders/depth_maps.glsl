// Depth-map helpers shared by the compute shaders that read maps rasterised by
// rasterize_depth.comp, and the shadow-map test of raster::ShadowMap::unoccluded (views.cpp) in
// the CPU's arithmetic. Include after declaring `uint shadowDepth[]` (a shadow map of
// ShadowFrame.size² ordered bits).

float inf() { return uintBitsToFloat(0x7F800000u); }
bool finite(float f) { return !isinf(f) && !isnan(f); }
int lroundf(float x) { return int(x >= 0.0 ? floor(x + 0.5) : ceil(x - 0.5)); }

// samples/moments.cpp's dot3, the order Eigen sums a 3-vector dot product in.
float dot3(vec3 a, vec3 b) {
    precise float r = (a.x * b.x + a.y * b.y) + a.z * b.z;
    return r;
}

float decode(uint b) {  // rasterize_depth.comp's orderedBits, inverted; 0: empty (-inf)
    if (b == 0u) return -inf();
    return (b & 0x80000000u) != 0u ? uintBitsToFloat(b & 0x7FFFFFFFu) : uintBitsToFloat(~b);
}

float tanOfAngle(float cosAngle, float maxTan) {
    precise float c = clamp(cosAngle, 1e-4, 1.0);
    return min(sqrt(1.0 - c * c) / c, maxTan);
}

// A shadow map's frame and depth-test options (raster::ShadowFrame, raster::DepthTestOptions).
struct ShadowTest {
    vec3 l, u, v;
    float originU, originV, scale, normalOffset, slopeScale, maxTan, constantBias;
    int size;
};

float shadowW(ShadowTest s, int x, int y) { return decode(shadowDepth[uint(y) * uint(s.size) + uint(x)]); }

float shadowLocalStep(ShadowTest s, int x, int y) {
    const float c = shadowW(s, x, y);
    float step = 0.0;
    const int dx[4] = int[4](1, -1, 0, 0), dy[4] = int[4](0, 0, 1, -1);
    for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= s.size || ny >= s.size) continue;
        const float w = shadowW(s, nx, ny);
        if (!finite(w)) continue;
        precise float d = abs(w - c);
        step = max(step, d);
    }
    return step;
}

// raster::ShadowMap::unoccluded: the point lifted along its normal, tested with the slope bias.
bool shadowUnoccluded(ShadowTest s, vec3 point, vec3 n) {
    precise float lift = s.normalOffset / s.scale;
    precise vec3 p = vec3(point.x + n.x * lift, point.y + n.y * lift, point.z + n.z * lift);
    precise float x = (dot3(p, s.u) - s.originU) * s.scale;
    precise float y = (dot3(p, s.v) - s.originV) * s.scale;
    const int ix = lroundf(x), iy = lroundf(y);
    if (ix < 0 || iy < 0 || ix >= s.size || iy >= s.size) return true;
    const float top = shadowW(s, ix, iy);
    if (!finite(top)) return true;
    precise float slope = max(tanOfAngle(dot3(n, s.l), s.maxTan) / s.scale, min(shadowLocalStep(s, ix, iy), s.maxTan / s.scale));
    precise float limit = top - (s.slopeScale * slope + s.constantBias);
    return dot3(p, s.l) >= limit;
}
