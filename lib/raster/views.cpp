#include "raster/views.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace relume::raster {

namespace {

float tanOfAngle(float cosAngle, float maxTan) {
    const float c = std::clamp(cosAngle, 1e-4f, 1.0f);
    return std::min(std::sqrt(1.0f - c * c) / c, maxTan);
}

// Largest change of the stored value between pixel (x, y) and its 4 neighbours, ignoring
// empty pixels: the map's own local slope per pixel.
float localStep(const DepthBuffer& b, int x, int y, float (*toDepth)(float)) {
    const float c = toDepth(b.at(x, y));
    float step = 0;
    const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (nx < 0 || ny < 0 || nx >= b.width || ny >= b.height) continue;
        const float w = b.at(nx, ny);
        if (!std::isfinite(w)) continue;
        step = std::max(step, std::abs(toDepth(w) - c));
    }
    return step;
}

float inverse(float w) { return 1.0f / w; }
float identity(float w) { return w; }

}  // namespace

std::vector<ScreenVertex> projectPinhole(const model::Mesh& mesh, const model::Camera& c) {
    std::vector<ScreenVertex> out(mesh.positions.size());
    const Eigen::Matrix3f R = c.R.cast<float>();
    const Eigen::Vector3f t = c.t.cast<float>();
    const float fx = static_cast<float>(c.fx), fy = static_cast<float>(c.fy);
    const float cx = static_cast<float>(c.cx), cy = static_cast<float>(c.cy);
    for (std::size_t i = 0; i < out.size(); ++i) {
        const Eigen::Vector3f q = R * mesh.positions[i] + t;
        if (q.z() <= 0) continue;
        const float iz = 1.0f / q.z();
        out[i] = {fx * q.x() * iz + cx, fy * q.y() * iz + cy, iz, true};
    }
    return out;
}

model::Camera CameraDepthMap::mapCameraFor(const model::Camera& camera, int maxSize) {
    const double s = std::min(1.0, static_cast<double>(maxSize) / std::max(camera.width, camera.height));
    model::Camera c = s < 1.0 ? camera.scaled(s) : camera;
    c.dist = {0, 0, 0, 0, 0};
    return c;
}

CameraDepthMap::CameraDepthMap(const model::Mesh& mesh, const model::Camera& camera, int maxSize,
                               int threads, bool keepTriangleIds, DepthTestOptions options)
    : m_options(options) {
    m_camera = mapCameraFor(camera, maxSize);
    m_fullFx = camera.fx;
    m_R = m_camera.R.cast<float>();
    m_t = m_camera.t.cast<float>();
    m_center = m_camera.center().cast<float>();
    m_constantBias = options.constantBias * model::bounds(mesh).diagonal();
    m_buffer = rasterize(projectPinhole(mesh, m_camera), mesh.triangles, m_camera.width,
                         m_camera.height, {keepTriangleIds, threads, kSamplingSlack});
}

float CameraDepthMap::depthAt(int x, int y) const {
    if (x < 0 || y < 0 || x >= m_buffer.width || y >= m_buffer.height) return std::numeric_limits<float>::infinity();
    const float w = m_buffer.at(x, y);
    return std::isfinite(w) ? 1.0f / w : std::numeric_limits<float>::infinity();
}

float CameraDepthMap::bias(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
    const Eigen::Vector3f q = m_R * p + m_t;
    const int ix = static_cast<int>(std::lround(m_camera.fx * q.x() / q.z() + m_camera.cx));
    const int iy = static_cast<int>(std::lround(m_camera.fy * q.y() / q.z() + m_camera.cy));
    const float footprint = q.z() / static_cast<float>(m_camera.fx);
    float slope = footprint * tanOfAngle(n.dot((m_center - p).normalized()), m_options.maxTan);
    if (ix >= 0 && iy >= 0 && ix < m_buffer.width && iy < m_buffer.height && std::isfinite(m_buffer.at(ix, iy)))
        slope = std::max(slope, std::min(localStep(m_buffer, ix, iy, inverse), footprint * m_options.maxTan));
    return m_options.slopeScale * slope + m_constantBias;
}

bool CameraDepthMap::visible(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
    const Eigen::Vector3f q = m_R * p + m_t;
    if (q.z() <= 0) return false;
    const int ix = static_cast<int>(std::lround(m_camera.fx * q.x() / q.z() + m_camera.cx));
    const int iy = static_cast<int>(std::lround(m_camera.fy * q.y() / q.z() + m_camera.cy));
    const float zMap = depthAt(ix, iy);
    if (!std::isfinite(zMap)) return true;  // nothing rasterised here: no occluder
    return q.z() <= zMap + bias(p, n);
}

ShadowFrame ShadowMap::frameFor(const model::Mesh& mesh, const Eigen::Vector3f& lightDir, int size) {
    ShadowFrame f;
    f.l = lightDir.normalized();
    // Any orthonormal basis (u, v) of the plane ⟂ L, chosen deterministically.
    const Eigen::Vector3f helper =
        std::abs(f.l.x()) < 0.9f ? Eigen::Vector3f::UnitX() : Eigen::Vector3f::UnitY();
    f.u = f.l.cross(helper).normalized();
    f.v = f.l.cross(f.u);
    float minU = 1e30f, maxU = -1e30f, minV = 1e30f, maxV = -1e30f;
    for (const auto& p : mesh.positions) {
        const float a = p.dot(f.u), b = p.dot(f.v);
        minU = std::min(minU, a);
        maxU = std::max(maxU, a);
        minV = std::min(minV, b);
        maxV = std::max(maxV, b);
    }
    const float extent = std::max({maxU - minU, maxV - minV, 1e-20f});
    // One pixel of margin on each side so that border vertices fall inside.
    f.scale = static_cast<float>(size - 3) / extent;
    f.originU = minU - 1.0f / f.scale;
    f.originV = minV - 1.0f / f.scale;
    return f;
}

std::vector<ScreenVertex> ShadowMap::screenVertices(const model::Mesh& mesh, const ShadowFrame& f) {
    std::vector<ScreenVertex> sv(mesh.positions.size());
    for (std::size_t i = 0; i < sv.size(); ++i) {
        const auto& p = mesh.positions[i];
        sv[i] = {(p.dot(f.u) - f.originU) * f.scale, (p.dot(f.v) - f.originV) * f.scale, p.dot(f.l), true};
    }
    return sv;
}

ShadowMap::ShadowMap(const model::Mesh& mesh, const Eigen::Vector3f& lightDir, int size,
                     int threads, DepthTestOptions options)
    : m_options(options) {
    const ShadowFrame f = frameFor(mesh, lightDir, size);
    m_l = f.l;
    m_u = f.u;
    m_v = f.v;
    m_scale = f.scale;
    m_originU = f.originU;
    m_originV = f.originV;
    m_constantBias = options.constantBias * model::bounds(mesh).diagonal();
    m_buffer = rasterize(screenVertices(mesh, f), mesh.triangles, size, size, {false, threads});
}

bool ShadowMap::unoccluded(const Eigen::Vector3f& point, const Eigen::Vector3f& n) const {
    // Normal offset: test a point lifted off the surface by a couple of map texels, which removes
    // the false self-shadowing of faceted meshes when the light grazes the surface.
    const Eigen::Vector3f p = point + n * (m_options.normalOffset / m_scale);
    const float x = (p.dot(m_u) - m_originU) * m_scale, y = (p.dot(m_v) - m_originV) * m_scale;
    const int ix = static_cast<int>(std::lround(x)), iy = static_cast<int>(std::lround(y));
    if (ix < 0 || iy < 0 || ix >= m_buffer.width || iy >= m_buffer.height) return true;
    const float top = m_buffer.at(ix, iy);
    if (!std::isfinite(top)) return true;
    const float slope = std::max(tanOfAngle(n.dot(m_l), m_options.maxTan) / m_scale,
                                 std::min(localStep(m_buffer, ix, iy, identity), m_options.maxTan / m_scale));
    return p.dot(m_l) >= top - (m_options.slopeScale * slope + m_constantBias);
}

bool ShadowMap::lit(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const {
    return n.dot(m_l) > 0 && unoccluded(p, n);
}

std::vector<bool> seenVertices(const model::Mesh& mesh, const model::Camera& camera, int maxSize, int threads) {
    const CameraDepthMap depth(mesh, camera, maxSize, threads);
    const Eigen::Vector3f center = camera.center().cast<float>();
    std::vector<bool> seen(mesh.vertexCount(), false);
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        const Eigen::Vector3f& p = mesh.positions[v];
        if (mesh.normals[v].dot(center - p) <= 0 || !depth.visible(p, mesh.normals[v])) continue;
        const auto pix = camera.project(p.cast<double>());
        seen[v] = pix && pix->x() >= 0 && pix->y() >= 0 && pix->x() <= camera.width - 1 && pix->y() <= camera.height - 1;
    }
    return seen;
}

}  // namespace relume::raster
