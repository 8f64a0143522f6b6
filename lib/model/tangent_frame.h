#pragma once
// The local frame of a vertex (tangent T, bitangent B, normal N), a function of the normal alone
// so that every part of Relume (fit, renderers, exports) derives the same frame without storing
// it. Frisvad's construction ("Building an orthonormal basis from a 3D unit vector without
// normalization", 2012), taken in the frame (x, −y, −z) of the world, i.e. the RTI light frame of
// a camera with R = I: continuous everywhere except near N = +z, where a fixed frame takes over.
// For an RTI relief (camera R = I, normals near −z, docs/method.md "RTI relief") T is the image's x axis
// and B its up axis, as RTI tools assume. Exports write T (B = N × T).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace relume::model {

struct TangentFrame {
    Eigen::Vector3f t, b, n;

    // The light (or any direction) in the frame: (L·T, L·B, L·N).
    Eigen::Vector3f local(const Eigen::Vector3f& d) const { return {d.dot(t), d.dot(b), d.dot(n)}; }
};

inline TangentFrame tangentFrame(const Eigen::Vector3f& n) {
    // m = (x, −y, −z) of n; the frame found for m is mapped back the same way (a rotation).
    const float mx = n.x(), my = -n.y(), mz = -n.z();
    if (mz < -0.9999999f) return {{0.0f, 1.0f, 0.0f}, {-1.0f, 0.0f, 0.0f}, n};
    const float a = 1.0f / (1.0f + mz);
    const float b = -mx * my * a;
    return {{1.0f - mx * mx * a, -b, mx}, {b, -(1.0f - my * my * a), my}, n};
}

}  // namespace relume::model
