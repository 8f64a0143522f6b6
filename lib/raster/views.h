#pragma once
// Depth maps seen from a camera and shadow maps seen from a directional light, with the
// visibility tests that use them (METHOD.md "One sample"). A point is tested against the depth of
// the nearest map pixel with a bias proportional to the depth slope: the larger of the map's own
// local slope (largest depth step to the 4 neighbours, which also covers noisy scans whose faces
// tilt away from the vertex normal) and the slope implied by the normal (footprint · tan of the
// angle to the view or light direction), times `slopeScale`, plus a small constant. Depth maps
// ignore lens distortion: they are rendered and queried in the same undistorted pinhole space.
#include <Eigen/Core>

#include "model/camera.h"
#include "model/mesh.h"
#include "raster/rasterizer.h"

namespace relume::raster {

struct DepthTestOptions {
    float slopeScale = 1.5f;   // k, in map pixels (the nearest pixel centre is ≤ 0.71 px away)
    float maxTan = 10.0f;      // grazing angles: caps tan(angle)
    float constantBias = 1e-5f;  // relative to the scene size (mesh bounding-box diagonal)
    float normalOffset = 2.0f;   // shadow maps: the tested point is lifted this many texels along N
};

class CameraDepthMap {
public:
    // The camera the map is rendered with: scaled so that the longest side is at most maxSize,
    // without distortion (for the GPU twin, which renders the same map).
    static model::Camera mapCameraFor(const model::Camera& camera, int maxSize);
    // Renders at the camera's resolution scaled so that the longest side is at most maxSize.
    CameraDepthMap(const model::Mesh& mesh, const model::Camera& camera, int maxSize, int threads,
                   bool keepTriangleIds = false, DepthTestOptions options = {});

    // True when the point is not hidden by other geometry (it may still be outside the image).
    bool visible(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;
    // The depth-test tolerance at a point, in camera z units (see the file comment).
    float bias(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;
    // Camera-frame depth of the surface the map shows at map pixel (x, y); +inf where empty.
    float depthAt(int x, int y) const;
    const model::Camera& mapCamera() const { return m_camera; }
    double fullFx() const { return m_fullFx; }  // fx of the camera before scaling
    const DepthBuffer& buffer() const { return m_buffer; }

private:
    model::Camera m_camera;  // scaled, undistorted
    double m_fullFx = 1;
    Eigen::Matrix3f m_R;
    Eigen::Vector3f m_t, m_center;
    DepthBuffer m_buffer;
    DepthTestOptions m_options;
    float m_constantBias;
};

// The orthographic frame of a shadow map: map pixel = ((p·u − originU)·scale, (p·v − originV)·scale),
// stored value p·l (larger: nearer the light).
struct ShadowFrame {
    Eigen::Vector3f l, u, v;
    float originU = 0, originV = 0, scale = 1;
};

class ShadowMap {
public:
    // The frame a map of `size` pixels along lightDir uses, and the mesh's vertices in it (for
    // the GPU twin, which renders the same map).
    static ShadowFrame frameFor(const model::Mesh& mesh, const Eigen::Vector3f& lightDir, int size);
    static std::vector<ScreenVertex> screenVertices(const model::Mesh& mesh, const ShadowFrame& frame);
    // Orthographic view along the world-frame light direction L (towards the light).
    ShadowMap(const model::Mesh& mesh, const Eigen::Vector3f& lightDir, int size, int threads,
              DepthTestOptions options = {});

    // True when N·L > 0 and nothing lies between the point and the light.
    bool lit(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;
    // Only the cast-shadow part (no N·L test), for renderers that handle N·L themselves.
    bool unoccluded(const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;

private:
    Eigen::Vector3f m_l, m_u, m_v;
    float m_originU = 0, m_originV = 0, m_scale = 1;  // pixel = (p·u − originU) · scale
    DepthBuffer m_buffer;
    DepthTestOptions m_options;
    float m_constantBias;
};

// Which vertices the camera sees: facing it (N·E > 0), not hidden in its depth map (rendered at
// most maxSize pixels on the longest side) and projecting inside the image.
std::vector<bool> seenVertices(const model::Mesh& mesh, const model::Camera& camera, int maxSize, int threads);

// Screen positions of the mesh's vertices for a pinhole camera without distortion (w = 1/z).
std::vector<ScreenVertex> projectPinhole(const model::Mesh& mesh, const model::Camera& camera);

}  // namespace relume::raster
