#include "samples/normal_equations.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "base/parallel.h"
#include "model/color.h"
#include "samples/basis_learning.h"
#include "samples/moments.h"

namespace relume::samples {

namespace {

constexpr std::size_t kBlock = 256;  // vertices whose rows stay in cache while photos stream past

}  // namespace

const std::vector<float>& srgbEncodings(int exponent) {
    // Above 1 (a colour correction's headroom) the sRGB curve goes on (extended sRGB), so that
    // brighter values stay brighter; renders clamp what the model predicts.
    static const std::array<std::vector<float>, kMaxRangeExponent + 1> tables = [] {
        std::array<std::vector<float>, kMaxRangeExponent + 1> all;
        for (int e = 0; e <= kMaxRangeExponent; ++e) {
            auto& t = all[e];
            t.resize(65536);
            const float range = static_cast<float>(1u << e);
            for (std::size_t i = 0; i < t.size(); ++i) {
                const float l = static_cast<float>(i) / 65535.0f * range;
                t[i] = l <= 1.0f ? model::linearToSrgb(l) : 1.055f * std::pow(l, 1.0f / 2.4f) - 0.055f;
            }
        }
        return all;
    }();
    return tables[std::clamp(exponent, 0, kMaxRangeExponent)];
}

// G += sign φφᵀ (upper triangle), b_c += sign φ y_c.
void addSampleToRow(double* row, int k, const float* phiF, const double* y, double sign) {
    double phi[model::kMaxBasis];
    for (int i = 0; i < k; ++i) phi[i] = phiF[i];
    double* g = row;
    for (int i = 0; i < k; ++i) {
        const double si = sign * phi[i];
        for (int j = i; j < k; ++j) *g++ += si * phi[j];
    }
    for (int c = 0; c < 3; ++c) {
        const double sy = sign * y[c];
        for (int i = 0; i < k; ++i) g[c * k + i] += sy * phi[i];
    }
}

model::BasisInput basisInput(const model::Mesh& mesh, std::size_t v, const Eigen::Vector3f& center,
                             const Eigen::Vector3f& light) {
    const Eigen::Vector3f& n = mesh.normals[v];
    const model::TangentFrame f = model::tangentFrame(mesh.frameNormal(v));
    const Eigen::Vector3f e = (center - mesh.positions[v]).normalized();
    const Eigen::Vector3f l = f.local(light);
    return {l.x(), l.y(), l.z(), reflectedDotEye(n, light, e), n.dot(light)};
}

void sampleInDomain(const Rgb16& rgb, model::FitDomain domain, double* y, int exponent) {
    if (domain == model::FitDomain::Srgb) {
        const auto& t = srgbEncodings(exponent);
        for (int c = 0; c < 3; ++c) y[c] = t[rgb[c]];
    } else {
        const double scale = static_cast<double>(1u << std::clamp(exponent, 0, kMaxRangeExponent));
        for (int c = 0; c < 3; ++c) y[c] = rgb[c] * scale / 65535.0;
    }
}

void NormalEquations::reset(model::ReflectanceModel model, model::FitDomain domain, std::size_t vertexCount) {
    m_model = model;
    m_domain = domain;
    m_terms = model::modelInfo(model).terms;
    m_stride = rowSize(m_terms);
    m_data.assign(vertexCount * m_stride, 0.0);
    m_counts.assign(vertexCount, 0);
}

void NormalEquations::accumulate(const model::Mesh& mesh, const PhotoSamples& photo, std::size_t begin,
                                 std::size_t end, double sign) {
    const Rgb16* rgb = photo.rgb().data();
    float phi[model::kMaxBasis];
    double y[3];
    forEachKept(photo, begin, end, [&](std::uint32_t v, std::size_t i) {
        model::evaluateBasis(m_model, basisInput(mesh, v, photo.cameraCenter(), photo.light()), phi, false,
                             m_learned.get());
        sampleInDomain(rgb[i], m_domain, y, photo.rangeExponent());
        addSampleToRow(m_data.data() + v * m_stride, m_terms, phi, y, sign);
        m_counts[v] += sign > 0 ? 1u : static_cast<std::uint32_t>(-1);
    });
}

void NormalEquations::rebuild(model::ReflectanceModel model, model::FitDomain domain, const model::Mesh& mesh,
                              const SampleStore& store, int threads,
                              std::shared_ptr<const model::LearnedBasis> learned) {
    reset(model, domain, mesh.vertexCount());
    if (model::modelInfo(model).learnedBasis && !(learned && learned->valid() && learned->terms == m_terms))
        learned = basisFor(model, domain, mesh, store, threads);  // none given, or not one for this model
    m_learned = model::modelInfo(model).learnedBasis ? std::move(learned) : nullptr;
    m_learnedFromPhotos = store.photos().size();
    const auto order = accumulationOrder(store);
    parallelRanges(
        vertexCount(), threads,
        [&](std::size_t begin, std::size_t end) {
            for (std::size_t block = begin; block < end; block += kBlock) {
                const std::size_t blockEnd = std::min(end, block + kBlock);
                for (std::size_t p : order) accumulate(mesh, store.photos()[p], block, blockEnd, +1.0);
            }
        },
        64);
}

std::shared_ptr<const model::LearnedBasis> NormalEquations::basisFor(model::ReflectanceModel model,
                                                                    model::FitDomain domain, const model::Mesh& mesh,
                                                                    const SampleStore& store, int threads) {
    if (!model::modelInfo(model).learnedBasis) return nullptr;
    BasisLearningOptions options;
    options.terms = model::modelInfo(model).terms;
    auto basis = learnBasis(mesh, store, domain, options, threads);
    // No sample at all: every vertex is unobserved; a constant basis keeps the fit, renders and
    // exports well formed.
    if (!basis.valid()) basis = model::LearnedBasis::constant(options.terms);
    return std::make_shared<const model::LearnedBasis>(std::move(basis));
}

void NormalEquations::prepare(model::ReflectanceModel model, model::FitDomain domain, std::size_t vertexCount,
                              std::shared_ptr<const model::LearnedBasis> learned, const SampleStore& store) {
    reset(model, domain, vertexCount);
    m_learned = model::modelInfo(model).learnedBasis ? std::move(learned) : nullptr;
    m_learnedFromPhotos = store.photos().size();
}

bool NormalEquations::basisOutgrown(const SampleStore& store) const {
    const std::size_t now = store.photos().size();
    return m_learned && now >= m_learnedFromPhotos + 2 && 4 * now >= 5 * m_learnedFromPhotos;
}

void NormalEquations::add(const model::Mesh& mesh, const PhotoSamples& photo, int threads) {
    parallelRanges(
        vertexCount(), threads, [&](std::size_t b, std::size_t e) { accumulate(mesh, photo, b, e, +1.0); }, 64);
}

void NormalEquations::subtract(const model::Mesh& mesh, const PhotoSamples& photo, int threads) {
    parallelRanges(
        vertexCount(), threads, [&](std::size_t b, std::size_t e) { accumulate(mesh, photo, b, e, -1.0); }, 64);
}

void NormalEquations::addBorrowed(const model::Mesh& mesh, const SampleStore& store,
                                  const Propagation& propagation, double sign, int threads) {
    parallelRanges(vertexCount(), threads, [&](std::size_t begin, std::size_t end) {
        float phi[model::kMaxBasis];
        double y[3];
        forEachBorrowed(propagation, begin, end, [&](std::size_t p, const BorrowedSample& b) {
            const PhotoSamples& photo = store.photos()[p];
            model::evaluateBasis(m_model, basisInput(mesh, b.origin, photo.cameraCenter(), photo.light()), phi,
                                 false, m_learned.get());
            sampleInDomain(photo.rgb()[photo.indexOf(b.origin)], m_domain, y, photo.rangeExponent());
            addSampleToRow(m_data.data() + b.vertex * m_stride, m_terms, phi, y, sign);
            m_counts[b.vertex] += sign > 0 ? 1u : static_cast<std::uint32_t>(-1);
        });
    });
}

}  // namespace relume::samples
