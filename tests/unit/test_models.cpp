// The reflectance model family (model/reflectance.h), its normal equations and fit
// (samples/normal_equations.h, fit/basis_fitter.h): exact recovery, nested fallback, the HSH
// basis, the tangent frame, the fit domains, and agreement with the paper's moments path.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "fit/basis_fitter.h"
#include "fit/fitter.h"
#include "model/color.h"
#include "model/tangent_frame.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "synth/shapes.h"

using namespace relume;

namespace {

// Photos of a mesh seen from `center`, each keeping every vertex the light reaches, with colours
// given by `shade(vertex, basis input)` (linear RGB).
template <class Shade>
samples::SampleStore storeOf(const model::Mesh& mesh, const Eigen::Vector3f& center, int photos, Shade&& shade,
                             unsigned seed = 1) {
    samples::SampleStore store(mesh.vertexCount());
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> az(0.0f, 2.0f * std::numbers::pi_v<float>), el(0.15f, 1.5f);
    for (int p = 0; p < photos; ++p) {
        const float a = az(rng), e = el(rng);
        const Eigen::Vector3f light(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
        samples::PhotoSamples ps(p + 1, mesh.vertexCount(), center, light);
        for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
            if (mesh.normals[v].dot(light) <= 0.05f) continue;
            const auto rgb = shade(v, samples::basisInput(mesh, v, center, light));
            samples::Rgb16 q;
            bool ok = true;
            for (int c = 0; c < 3; ++c) {
                ok = ok && rgb[c] >= 0 && rgb[c] < 1;
                q[c] = static_cast<std::uint16_t>(std::lround(std::clamp(rgb[c], 0.0f, 1.0f) * 65535.0f));
            }
            if (ok) ps.append(v, q);
        }
        ps.finish();
        store.add(std::move(ps));
    }
    return store;
}

// Coefficients of `m` that keep values in (0, 1) over the hemisphere: a base and small terms.
model::Coefficients smallCoefficients(model::ReflectanceModel m, unsigned seed) {
    const auto& info = model::modelInfo(m);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    model::Coefficients c{};
    const int k = info.terms;
    if (info.luminance) {
        c[0] = 1.2f;
        for (int j = 1; j < k; ++j) c[j] = 0.04f * u(rng);
        c[k] = 0.5f, c[k + 1] = 0.4f, c[k + 2] = 0.3f;
        return c;
    }
    for (int ch = 0; ch < 3; ++ch) {
        c[ch * k] = 0.4f + 0.1f * ch;
        for (int j = 1; j < k; ++j) c[ch * k + j] = 0.03f * u(rng);
    }
    if (m == model::ReflectanceModel::Hsh1 || m == model::ReflectanceModel::Hsh2 ||
        m == model::ReflectanceModel::Hsh1Spec)
        for (int ch = 0; ch < 3; ++ch) c[ch * k] *= 2.5f;  // H_0 = 1/√(2π) ≈ 0.4
    return c;
}

// The learned model's basis in these tests: low-order polynomials of the octahedral (s, t)
// tabulated on an 8 × 8 grid; their bilinear reading is the truth.
const std::shared_ptr<const model::LearnedBasis>& polynomialBasis() {
    static const std::shared_ptr<const model::LearnedBasis> basis = [] {
        auto b = std::make_shared<model::LearnedBasis>();
        b->grid = 8;
        b->terms = 9;
        b->values.resize(9 * 64);
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                const float s = -1 + 2.0f * i / 7, t = -1 + 2.0f * j / 7;
                const float f[9] = {1, s, t, s * s, s * t, t * t, s * s * s, s * s * t, s * t * t};
                for (int k = 0; k < 9; ++k) b->values[k * 64 + j * 8 + i] = f[k];
            }
        return b;
    }();
    return basis;
}

std::array<float, 3> domainValue(model::ReflectanceModel m, const model::Coefficients& c, const model::BasisInput& in) {
    float phi[model::kMaxBasis];
    model::evaluateBasis(m, in, phi, false, polynomialBasis().get());
    return model::combine(m, c, phi);
}

}  // namespace

TEST(Models, EveryModelFitsInTwentySevenFloats) {
    for (auto m : model::allModels()) {
        const auto& info = model::modelInfo(m);
        EXPECT_LE(info.floats(), 27) << info.name;
        EXPECT_LE(info.terms, model::kMaxBasis) << info.name;
        EXPECT_EQ(info.levels.back(), info.terms) << info.name;
        EXPECT_EQ(static_cast<int>(model::coefficientNames(m).size()), info.floats()) << info.name;
        EXPECT_EQ(model::parseModel(info.name), m);
    }
    EXPECT_EQ(model::coefficientNames(model::ReflectanceModel::CosCubic).front(), "relume_r0");
    EXPECT_EQ(model::coefficientNames(model::ReflectanceModel::Hsh2).back(), "relume_hsh2_b8");
    EXPECT_EQ(model::coefficientNames(model::ReflectanceModel::LumHsh3).back(), "relume_lum_hsh3_kb");
    EXPECT_FALSE(model::parseModel("hsh3"));
}

TEST(Models, HemisphericalHarmonicsAreOrthonormalOnTheHemisphere) {
    // ∫ H_i H_j dω over the upper hemisphere = δ_ij (Gautron et al. 2004), by a midpoint rule.
    constexpr int nt = 400, np = 400;
    double gram[16][16] = {};
    float phi[model::kMaxBasis];
    for (int a = 0; a < nt; ++a) {
        const double theta = (a + 0.5) * (std::numbers::pi / 2) / nt;
        for (int b = 0; b < np; ++b) {
            const double p = (b + 0.5) * 2 * std::numbers::pi / np;
            const model::BasisInput in{static_cast<float>(std::sin(theta) * std::cos(p)),
                                       static_cast<float>(std::sin(theta) * std::sin(p)),
                                       static_cast<float>(std::cos(theta)), 0.0f};
            model::evaluateBasis(model::ReflectanceModel::LumHsh3, in, phi);  // its first 16: order 3
            const double dw = std::sin(theta) * (std::numbers::pi / 2 / nt) * (2 * std::numbers::pi / np);
            for (int i = 0; i < 16; ++i)
                for (int j = 0; j < 16; ++j) gram[i][j] += phi[i] * phi[j] * dw;
        }
    }
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j) EXPECT_NEAR(gram[i][j], i == j ? 1.0 : 0.0, 2e-3) << i << "," << j;
}

TEST(Models, TangentFrameIsOrthonormalRightHandedAndMatchesTheRtiImageAxes) {
    // An RTI relief's camera (R = I) looks along +z: a facing normal is −z; T is the image's x axis
    // and B its up axis (world −y).
    const auto f = model::tangentFrame({0, 0, -1});
    EXPECT_NEAR((f.t - Eigen::Vector3f(1, 0, 0)).norm(), 0, 1e-6);
    EXPECT_NEAR((f.b - Eigen::Vector3f(0, -1, 0)).norm(), 0, 1e-6);
    std::mt19937 rng(5);
    std::normal_distribution<float> g;
    for (int i = 0; i < 1000; ++i) {
        const Eigen::Vector3f n = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
        const auto fr = model::tangentFrame(n);
        EXPECT_NEAR(fr.t.norm(), 1, 1e-4);
        EXPECT_NEAR(fr.b.norm(), 1, 1e-4);
        EXPECT_NEAR(fr.t.dot(n), 0, 1e-4);
        EXPECT_NEAR(fr.b.dot(n), 0, 1e-4);
        EXPECT_NEAR((n.cross(fr.t) - fr.b).norm(), 0, 1e-3);
    }
    // Continuous away from the pole at +z: a small tilt moves the frame a little.
    const auto g0 = model::tangentFrame(Eigen::Vector3f(0.3f, -0.2f, -0.93f).normalized());
    const auto g1 = model::tangentFrame(Eigen::Vector3f(0.301f, -0.2f, -0.93f).normalized());
    EXPECT_LT((g0.t - g1.t).norm(), 5e-3);
}

TEST(Models, EveryModelRecoversItsOwnCoefficientsFromExactSamples) {
    const auto mesh = synth::makeIcosphere(2);
    const Eigen::Vector3f center(0.3f, -0.2f, 6.0f);
    for (auto m : model::allModels()) {
        const auto truth = smallCoefficients(m, 7);
        const auto store = storeOf(mesh, center, 60, [&](std::uint32_t, const model::BasisInput& in) {
            return domainValue(m, truth, in);
        });
        const auto& info = model::modelInfo(m);
        samples::NormalEquations eq;
        eq.rebuild(m, model::FitDomain::Linear, mesh, store, 2, info.learnedBasis ? polynomialBasis() : nullptr);
        const auto fit = fit::fitVertices(eq);
        EXPECT_EQ(fit.learned.get(), info.learnedBasis ? polynomialBasis().get() : nullptr) << info.name;
        std::size_t compared = 0;
        double worst = 0;
        const bool lobes = info.firstLobe < info.terms;
        for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
            if (fit.state[v] != fit::VertexState::Fitted || eq.sampleCount(v) < 40) continue;
            ++compared;
            // Compare predictions at new lights; the damped lobe terms only at the photos' lights.
            for (int s = 0; s < 20; ++s) {
                if (lobes) {
                    const auto& photo = store.photos()[s];
                    if (!photo.has(static_cast<std::uint32_t>(v))) continue;
                    const auto in = samples::basisInput(mesh, v, center, photo.light());
                    const auto want = domainValue(m, truth, in), got = domainValue(m, fit.coefficients[v], in);
                    for (int c = 0; c < 3; ++c) worst = std::max(worst, static_cast<double>(std::abs(want[c] - got[c])));
                    continue;
                }
                const float a = 0.7f * s, e = 0.2f + 0.06f * s;
                const Eigen::Vector3f l(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
                if (mesh.normals[v].dot(l) <= 0.1f) continue;
                const auto in = samples::basisInput(mesh, v, center, l);
                const auto want = domainValue(m, truth, in), got = domainValue(m, fit.coefficients[v], in);
                for (int c = 0; c < 3; ++c) worst = std::max(worst, static_cast<double>(std::abs(want[c] - got[c])));
            }
        }
        EXPECT_GT(compared, mesh.vertexCount() / 5) << info.name;
        EXPECT_LT(worst, lobes ? 1e-2 : 2e-3) << info.name;  // 16-bit samples; the lobes' damping
    }
}

TEST(Models, GeneralNormalEquationsAgreeWithThePapersMoments) {
    const auto mesh = synth::makeIcosphere(2);
    const Eigen::Vector3f center(0.0f, 0.4f, 5.0f);
    for (auto m : {model::ReflectanceModel::Cubic, model::ReflectanceModel::CosCubic}) {
        const auto truth = smallCoefficients(m, 3);
        const auto store = storeOf(mesh, center, 30, [&](std::uint32_t, const model::BasisInput& in) {
            return domainValue(m, truth, in);
        });
        const auto moments = samples::Moments::build(m, mesh, store, 2);
        samples::NormalEquations eq;
        eq.rebuild(m, model::FitDomain::Linear, mesh, store, 2);
        const auto a = fit::fitVertices(moments);
        const auto b = fit::fitVertices(eq);
        for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
            ASSERT_EQ(a.state[v] == fit::VertexState::Unobserved, b.state[v] == fit::VertexState::Unobserved);
            if (a.state[v] != fit::VertexState::Fitted || b.state[v] != fit::VertexState::Fitted) continue;
            for (int x = 0; x <= 10; ++x) {
                const model::BasisInput in{0, 0, 0.8f, -0.2f + 0.12f * x, 0.8f};
                const auto pa = domainValue(m, a.coefficients[v], in), pb = domainValue(m, b.coefficients[v], in);
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(pa[c], pb[c], 5e-4) << model::modelName(m) << " v " << v;
            }
        }
    }
}

TEST(Models, SubtractingAPhotoUndoesAddingIt) {
    const auto mesh = synth::makeIcosphere(1);
    const Eigen::Vector3f center(0, 0, 5);
    const auto truth = smallCoefficients(model::ReflectanceModel::Hsh2, 1);
    const auto store = storeOf(mesh, center, 12, [&](std::uint32_t, const model::BasisInput& in) {
        return domainValue(model::ReflectanceModel::Hsh2, truth, in);
    });
    samples::NormalEquations eq, ref;
    eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, mesh, store, 2);
    ref = eq;
    eq.add(mesh, store.photos()[3], 2);
    eq.subtract(mesh, store.photos()[3], 2);
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        EXPECT_EQ(eq.sampleCount(v), ref.sampleCount(v));
        for (std::size_t i = 0; i < eq.stride(); ++i) EXPECT_NEAR(eq.row(v)[i], ref.row(v)[i], 1e-9);
    }
}

TEST(Models, TooFewSamplesFallBackToANestedLowerModel) {
    // One vertex, hsh2 (levels 1, 4, 9): 9+ samples give the full model, 4–8 hsh1, 1–3 a constant.
    const auto m = model::ReflectanceModel::Hsh2;
    const auto truth = smallCoefficients(m, 2);
    for (const auto& [count, level] : {std::pair{12, 2}, {6, 1}, {2, 0}}) {
        std::vector<double> row(samples::rowSize(9), 0.0);
        for (int s = 0; s < count; ++s) {
            const float a = 1.1f * s, e = 0.3f + 0.1f * s;
            const model::BasisInput in{std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e), 0};
            float phi[model::kMaxBasis];
            model::evaluateBasis(m, in, phi);
            const auto v = model::combine(m, truth, phi);
            const double y[3] = {v[0], v[1], v[2]};
            samples::addSampleToRow(row.data(), 9, phi, y, +1.0);
        }
        const auto f = fit::fitBasisRow(m, row.data(), static_cast<std::uint32_t>(count));
        EXPECT_EQ(f.degree, level) << count << " samples";
        for (int j = model::modelInfo(m).levels[level]; j < 9; ++j) EXPECT_EQ(f.coefficients[j], 0.0f);
        EXPECT_EQ(fit::vertexState(f.degree, 2), level == 2 ? fit::VertexState::Fitted : fit::VertexState::UnderDetermined);
    }
    // The same light over and over determines only a constant, whatever the count.
    std::vector<double> row(samples::rowSize(9), 0.0);
    float phi[model::kMaxBasis];
    model::evaluateBasis(m, {0.3f, 0.2f, 0.93f, 0}, phi);
    const double y[3] = {0.5, 0.4, 0.3};
    for (int s = 0; s < 30; ++s) samples::addSampleToRow(row.data(), 9, phi, y, +1.0);
    const auto f = fit::fitBasisRow(m, row.data(), 30);
    EXPECT_EQ(f.degree, 0);
    float phi0[model::kMaxBasis];
    model::evaluateBasis(m, {0.3f, 0.2f, 0.93f, 0}, phi0);
    EXPECT_NEAR(model::combine(m, f.coefficients, phi0)[0], 0.5f, 1e-4);
}

TEST(Models, TheSrgbDomainFitsEncodedValuesAndRendersThemDecoded) {
    // A constant linear colour: in the sRGB domain the constant term is its encoding.
    const auto mesh = synth::makeIcosphere(1);
    const Eigen::Vector3f center(0, 0, 5);
    const std::array<float, 3> linear{0.05f, 0.2f, 0.6f};
    const auto store = storeOf(mesh, center, 20, [&](std::uint32_t, const model::BasisInput&) { return linear; });
    samples::NormalEquations eq;
    eq.rebuild(model::ReflectanceModel::Ptm, model::FitDomain::Srgb, mesh, store, 2);
    const auto fit = fit::fitVertices(eq);
    EXPECT_EQ(fit.domain, model::FitDomain::Srgb);
    const model::BasisInput in{0.2f, -0.1f, 0.97f, 0.5f};
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        if (fit.state[v] != fit::VertexState::Fitted) continue;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(fit.coefficients[v][c * 6], model::linearToSrgb(linear[c]), 2e-4);
        const auto back = model::evaluateLinear(fit.model, fit.domain, fit.coefficients[v], in);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(back[c], linear[c], 5e-4);
    }
}

TEST(Models, TheLearnedModelLearnsItsBasisFromTheStoreAndAgainAsPhotosAccumulate) {
    // Vertices mixing three light functions of their frame's light (ambient, Lambert, a lobe
    // towards +u) with weights of their own: the learned model carries all three.
    const auto mesh = synth::makeIcosphere(2);
    const Eigen::Vector3f center(0.3f, -0.2f, 6.0f);
    auto shade = [&](std::uint32_t v, const model::BasisInput& in) {
        const float w = std::max(in.w, 0.0f), lobe = std::pow(std::max(in.u, 0.0f), 3.0f);
        const float a = 0.2f + 0.1f * static_cast<float>(v % 3), b = 0.3f + 0.2f * static_cast<float>(v % 5) / 4;
        const float c = 0.3f * static_cast<float>(v % 7) / 6;
        return std::array<float, 3>{a + b * w + c * lobe, a + 0.8f * b * w, 0.5f * a + b * w + 0.5f * c * lobe};
    };
    const auto store = storeOf(mesh, center, 60, shade, 4);
    samples::NormalEquations eq;
    eq.rebuild(model::ReflectanceModel::Learned, model::FitDomain::Linear, mesh, store, 2);
    ASSERT_TRUE(eq.learnedBasis() && eq.learnedBasis()->valid());
    const auto fit = fit::fitVertices(eq);
    double worst = 0, squared = 0;
    std::size_t compared = 0, values = 0;
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        if (fit.state[v] != fit::VertexState::Fitted || eq.sampleCount(v) < 30) continue;
        ++compared;
        for (int s = 0; s < 10; ++s) {
            const float a = 0.7f * s + 0.2f, e = 0.3f + 0.1f * s;
            const Eigen::Vector3f l(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
            if (mesh.normals[v].dot(l) <= 0.3f) continue;  // within the lights the fit saw
            const auto in = samples::basisInput(mesh, v, center, l);
            const auto want = shade(static_cast<std::uint32_t>(v), in);
            const auto got = model::evaluateLinear(fit.model, fit.domain, fit.coefficients[v], in, false, 1.0f,
                                                   fit.learned.get());
            for (int c = 0; c < 3; ++c) {
                const double err = std::abs(want[c] - got[c]);
                worst = std::max(worst, err);
                squared += err * err;
                ++values;
            }
        }
    }
    const double rms = std::sqrt(squared / static_cast<double>(std::max<std::size_t>(values, 1)));
    std::cout << "learned from the store, at new lights: RMS " << rms << ", worst " << worst << "\n";
    EXPECT_GT(compared, mesh.vertexCount() / 5);
    EXPECT_LT(rms, 0.02);
    // Photos added one by one keep the basis until they are a quarter more than it was learned
    // from; then the session rebuilds (Session::refreshMoments).
    samples::SampleStore grown(mesh.vertexCount());
    for (const auto& photo : store.photos()) grown.add(photo);
    const auto more = storeOf(mesh, center, 15, shade, 9);
    for (int i = 0; i < 15; ++i) {
        auto photo = more.photos()[i];
        samples::PhotoSamples renumbered = samples::PhotoSamples::fromParts(
            100 + i, mesh.vertexCount(), photo.cameraCenter(), photo.light(), 0, photo.bits(), photo.rgb());
        grown.add(renumbered);
        eq.add(mesh, grown.photos().back(), 2);
        EXPECT_EQ(eq.basisOutgrown(grown), grown.photos().size() >= 75) << grown.photos().size();
    }
    EXPECT_EQ(eq.learnedBasis().get(), fit.learned.get());  // add() never swaps the basis
    // Without any sample, a constant basis: every vertex unobserved, nothing ill-formed.
    samples::NormalEquations empty;
    empty.rebuild(model::ReflectanceModel::Learned, model::FitDomain::Srgb, mesh, samples::SampleStore(mesh.vertexCount()), 1);
    ASSERT_TRUE(empty.learnedBasis() && empty.learnedBasis()->valid());
    EXPECT_EQ(fit::fitVertices(empty).count(fit::VertexState::Unobserved), mesh.vertexCount());
}
