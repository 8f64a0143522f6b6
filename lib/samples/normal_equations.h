#pragma once
// Per-vertex normal equations of any linear reflectance model (model/reflectance.h): with the
// model's K basis values φ of each sample and y its colour in the fit domain,
//   G = Σ φ φᵀ  (K(K+1)/2 numbers, the upper triangle row by row)
//   b_c = Σ φ y_c  (3 × K numbers)
// in double precision. Adding a photo adds to them, O(kept samples of that photo), so a refit
// after each photo stays O(vertices). For the polynomial models in linear RGB the moments
// (samples/moments.h) hold the same system in 19 numbers, which the GPU twin also uses.
#include <cstdint>
#include <memory>
#include <vector>

#include "model/mesh.h"
#include "model/reflectance.h"
#include "model/tangent_frame.h"
#include "samples/propagation.h"
#include "samples/sample_store.h"

namespace relume::samples {

// The basis input of vertex v's sample from a photo: the light in v's frame (about its frame
// normal) and x = R·E (about its normal).
model::BasisInput basisInput(const model::Mesh& mesh, std::size_t v, const Eigen::Vector3f& center,
                             const Eigen::Vector3f& light);
// A stored sample in the fit domain; exponent: its photo's PhotoSamples::rangeExponent.
void sampleInDomain(const Rgb16& rgb, model::FitDomain domain, double* y, int exponent = 0);
// The sRGB encodings of every 16-bit value of a photo with this range exponent (what
// sampleInDomain reads), computed once.
const std::vector<float>& srgbEncodings(int exponent = 0);

// One vertex's row: its size for K terms, and one sample added to it with sign ±1.
inline std::size_t rowSize(int terms) { return static_cast<std::size_t>(terms * (terms + 1) / 2 + 3 * terms); }
void addSampleToRow(double* row, int terms, const float* phi, const double* y, double sign);

class NormalEquations {
public:
    NormalEquations() = default;

    // For the learned model, the basis is learned from `store` first (samples/basis_learning.h),
    // unless one is given; later add() and subtract() keep it.
    void rebuild(model::ReflectanceModel model, model::FitDomain domain, const model::Mesh& mesh,
                 const SampleStore& store, int threads,
                 std::shared_ptr<const model::LearnedBasis> learned = nullptr);
    void add(const model::Mesh& mesh, const PhotoSamples& photo, int threads);
    void subtract(const model::Mesh& mesh, const PhotoSamples& photo, int threads);
    // The GPU twin's entry (samples/gpu_normal_equations.h): zeroed equations of `model` for
    // `vertexCount` vertices holding `learned` (the learned model's basis, learned from `store`
    // for basisOutgrown), to be filled through data() and countData().
    void prepare(model::ReflectanceModel model, model::FitDomain domain, std::size_t vertexCount,
                 std::shared_ptr<const model::LearnedBasis> learned, const SampleStore& store);
    double* data() { return m_data.data(); }
    std::uint32_t* countData() { return m_counts.data(); }
    // The learned model's basis for `store`, as rebuild() learns it (null for other models).
    static std::shared_ptr<const model::LearnedBasis> basisFor(model::ReflectanceModel model, model::FitDomain domain,
                                                               const model::Mesh& mesh, const SampleStore& store,
                                                               int threads);
    // Borrowed samples added (+1) or taken out (−1), with the origin's basis input and colour
    // (as Moments::addBorrowed).
    void addBorrowed(const model::Mesh& mesh, const SampleStore& store, const Propagation& propagation,
                     double sign, int threads = 1);

    model::ReflectanceModel model() const { return m_model; }
    model::FitDomain domain() const { return m_domain; }
    int terms() const { return m_terms; }
    // The learned model's basis (null for the other models).
    const std::shared_ptr<const model::LearnedBasis>& learnedBasis() const { return m_learned; }
    // Whether the store has grown since the basis was learned (by a quarter of its photos, and
    // at least 2) enough to learn it again: rebuilding then keeps the refits after each photo
    // O(vertices) amortised, while a basis learned from the first few photos does not stay.
    bool basisOutgrown(const SampleStore& store) const;
    std::size_t vertexCount() const { return m_counts.size(); }
    // Vertex v's numbers: the packed upper triangle of G, then b_r, b_g, b_b.
    const double* row(std::size_t v) const { return m_data.data() + v * m_stride; }
    std::size_t stride() const { return m_stride; }
    std::uint32_t sampleCount(std::size_t v) const { return m_counts[v]; }
    const std::vector<std::uint32_t>& sampleCounts() const { return m_counts; }
    std::size_t memoryBytes() const { return m_data.size() * sizeof(double) + m_counts.size() * 4; }

private:
    void reset(model::ReflectanceModel model, model::FitDomain domain, std::size_t vertexCount);
    void accumulate(const model::Mesh& mesh, const PhotoSamples& photo, std::size_t begin,
                    std::size_t end, double sign);

    model::ReflectanceModel m_model = model::ReflectanceModel::CosCubic;
    model::FitDomain m_domain = model::FitDomain::Linear;
    int m_terms = 0;
    std::size_t m_stride = 0;
    std::vector<double> m_data;
    std::vector<std::uint32_t> m_counts;
    std::shared_ptr<const model::LearnedBasis> m_learned;
    std::size_t m_learnedFromPhotos = 0;
};

}  // namespace relume::samples
