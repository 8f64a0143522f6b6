#pragma once
// Renders synthetic photos: a mesh with a known material under a directional light, seen by a
// pinhole camera (with its distortion), optionally with cast shadows and a chrome sphere in the
// frame whose highlight shows the light (a small disc light of the given angular radius
// reflected in a mirror ball). Output: linear RGB float, not clipped (writers clip).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "base/job.h"
#include "model/camera.h"
#include "model/mesh.h"
#include "synth/materials.h"

namespace relume::synth {

struct Sphere {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world
    double radius = 1;
};

struct SyntheticPhotoOptions {
    double ambient = 0.0;  // added to every lit or shadowed object pixel, × albedo-free white
    std::optional<Sphere> sphere;
    double lightAngularRadiusDeg = 2.0;
    double highlightRadiance = 4.0;   // clips in 8-bit output, as a real highlight does
    double environment = 0.03;        // what the sphere reflects elsewhere (a dim room)
    int sphereSamples = 4;            // sphere pixels are averaged over n × n sub-pixel rays (a lens's blur)
    int shadowMapSize = 2048;
    // Render this sphere analytically in place of the mesh, which approximates it (its vertices
    // lie on it): the photo is then smooth across the mesh's faces, for fixtures that must be
    // exact at the vertices. Materials see the sphere's point and normal; no triangle.
    std::optional<Sphere> analyticObject;
    // Render only this rectangle of the image (the rest stays black): tests that look at a
    // sphere's highlight need only the pixels around it.
    std::optional<cv::Rect> region;
};

cv::Mat renderSyntheticPhoto(const model::Mesh& mesh, const Material& material,
                             const model::Camera& camera, const Eigen::Vector3d& light,
                             const SyntheticPhotoOptions& options = {},
                             const Job& job = Job::quiet());

// Points on the exact image outline of a sphere seen by a pinhole camera (no distortion): the
// projections of the cone of rays tangent to it, an ellipse when the sphere is off-axis.
std::vector<Eigen::Vector2d> sphereSilhouette(const model::Camera& camera, const Sphere& sphere, int points = 90);

// A chrome sphere placed near a corner of the image at the depth of the mesh centre, with a
// radius of `radiusFraction` of the image height, not overlapping the mesh in the image.
Sphere placeSphereInCorner(const model::Mesh& mesh, const model::Camera& camera,
                                 double radiusFraction = 0.07);

}  // namespace relume::synth
