#pragma once
// Known reflectances for synthetic scenes. Vectors are world-frame units; colours linear RGB.
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "model/mesh.h"
#include "model/reflectance.h"

namespace relume::synth {

struct ShadingPoint {
    Eigen::Vector3f p, n, l, e;  // position, unit normal, unit light, unit eye (towards camera)
    const model::Triangle* triangle;
    Eigen::Vector3f bary;
};

class Material {
public:
    virtual ~Material() = default;
    virtual Eigen::Vector3f shade(const ShadingPoint& s) const = 0;
    // False for the exact-model fixtures: they are rendered without cast shadows (attached
    // shadows, N·L ≤ 0, stay black) so that every lit pixel follows the formula.
    virtual bool castsShadows() const = 0;
};

// Exactly one of Relume's models, black where N·L ≤ 0. Its coefficients are either per vertex,
// interpolated across faces (what the relighting renderer does), or a smooth field of the
// position evaluated at the shading point; the field makes photos smooth functions of the image
// position, so that bilinear samples at the vertices are exact to second order.
class CoefficientMaterial : public Material {
public:
    using Field = std::function<model::Coefficients(const Eigen::Vector3f& p)>;
    CoefficientMaterial(model::ReflectanceModel m, std::vector<model::Coefficients> perVertex)
        : m_model(m), m_coefficients(std::move(perVertex)) {}
    CoefficientMaterial(model::ReflectanceModel m, const model::Mesh& mesh, Field field);
    // A smoothly varying field (about one period over the object) whose values stay in
    // [0.05, 0.9] for every x in [−1, 1], so that photos never clip.
    static CoefficientMaterial smooth(const model::Mesh& mesh, model::ReflectanceModel m);

    Eigen::Vector3f shade(const ShadingPoint& s) const override;
    bool castsShadows() const override { return false; }
    // The truth at the vertices (the field's values there, or the per-vertex coefficients).
    const std::vector<model::Coefficients>& coefficients() const { return m_coefficients; }
    model::ReflectanceModel model() const { return m_model; }

private:
    model::ReflectanceModel m_model;
    std::vector<model::Coefficients> m_coefficients;
    Field m_field;  // empty: interpolate m_coefficients
};

// Lambert diffuse + GGX specular (Smith-Schlick visibility, Schlick Fresnel) with per-vertex
// albedo and roughness, lit by a light of irradiance `intensity` (a white Lambertian surface
// facing the light shows `intensity`).
class LambertGgxMaterial : public Material {
public:
    struct Vertex {
        Eigen::Vector3f albedo;
        float roughness;  // GGX α = roughness²
    };
    LambertGgxMaterial(std::vector<Vertex> perVertex, float f0 = 0.04f, float intensity = 0.9f)
        : m_vertices(std::move(perVertex)), m_f0(f0), m_intensity(intensity) {}
    // Patches of different colours and roughness (0.15–0.6), varying over the object.
    static LambertGgxMaterial procedural(const model::Mesh& mesh);

    Eigen::Vector3f shade(const ShadingPoint& s) const override;
    bool castsShadows() const override { return true; }

private:
    std::vector<Vertex> m_vertices;
    float m_f0, m_intensity;
};

}  // namespace relume::synth
