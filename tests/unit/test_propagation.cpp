#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "model/mesh.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "samples/propagation.h"

using namespace relume;

namespace {

// A flat n × n grid in the z = 0 plane, normals +z, two triangles a cell.
model::Mesh grid(int n) {
    model::Mesh m;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            m.positions.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
            m.normals.emplace_back(0.0f, 0.0f, 1.0f);
        }
    auto at = [n](int x, int y) { return static_cast<std::uint32_t>(y * n + x); };
    for (int y = 0; y + 1 < n; ++y)
        for (int x = 0; x + 1 < n; ++x) {
            m.triangles.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
            m.triangles.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
        }
    return m;
}

Eigen::Vector3f lightOf(int k) {
    const float a = 0.7f * static_cast<float>(k) + 0.3f;
    return Eigen::Vector3f(std::cos(a) * 0.6f, std::sin(a) * 0.6f, 0.8f).normalized();
}

// Photos 0..photos-1, each keeping a sample for the vertices `keeps(photo, v)` says; the colour
// encodes the vertex so that a borrowed sample shows where it came from.
samples::SampleStore store(const model::Mesh& m, int photos, const std::function<bool(int, std::uint32_t)>& keeps) {
    samples::SampleStore s(m.vertexCount());
    for (int p = 0; p < photos; ++p) {
        samples::PhotoSamples ps(p + 1, m.vertexCount(), {1.0f, 1.0f, 3.0f}, lightOf(p));
        for (std::uint32_t v = 0; v < m.vertexCount(); ++v)
            if (keeps(p, v)) ps.append(v, {static_cast<std::uint16_t>(1000 * (v + 1)), 500, 500});
        ps.finish();
        s.add(std::move(ps));
    }
    return s;
}

struct Fixture {
    model::Mesh mesh;
    model::VertexRings rings;
    samples::SampleStore samples;
    std::vector<bool> seen;
    std::vector<const std::vector<bool>*> sees;
    Fixture(model::Mesh m, int photos, const std::function<bool(int, std::uint32_t)>& keeps)
        : mesh(std::move(m)), rings(model::vertexRings(mesh)), samples(store(mesh, photos, keeps)),
          seen(mesh.vertexCount(), true), sees(static_cast<std::size_t>(photos), &seen) {}
    samples::Propagation run(samples::PropagationOptions o = {}) const {
        return samples::propagateSamples(mesh, rings, samples, sees, o, 0.05f);
    }
};

double sampleAngle(const model::Mesh& m, const samples::PhotoSamples& p, std::uint32_t v) {
    const Eigen::Vector3f e = (p.cameraCenter() - m.positions[v]).normalized();
    return std::acos(std::clamp(static_cast<double>(samples::reflectedDotEye(m.normals[v], p.light(), e)), -1.0, 1.0));
}

}  // namespace

TEST(Propagation, RingsListEachEdgeNeighbourOnce) {
    const auto r = model::vertexRings(grid(3));
    // The centre of a 3 × 3 grid with diagonals from (0,0) to (2,2): 6 neighbours.
    EXPECT_EQ(std::vector<std::uint32_t>(r.begin(4), r.end(4)), (std::vector<std::uint32_t>{0, 1, 3, 5, 7, 8}));
    EXPECT_EQ(std::vector<std::uint32_t>(r.begin(0), r.end(0)), (std::vector<std::uint32_t>{1, 3, 4}));
}

TEST(Propagation, AVertexWithoutSamplesBorrowsOneAPhotoFromItsNeighbours) {
    const Fixture f(grid(3), 5, [](int, std::uint32_t v) { return v != 4; });
    const auto r = f.run();
    EXPECT_EQ(r.receivers, 1u);
    EXPECT_EQ(r.samples, 5u);
    EXPECT_TRUE(r.converged);
    for (const auto& photo : r.borrowed) {
        ASSERT_EQ(photo.size(), 1u);
        EXPECT_EQ(photo[0].vertex, 4u);
        EXPECT_NE(photo[0].origin, 4u);
    }
}

TEST(Propagation, WellCoveredVerticesReceiveNothing) {
    // Vertex 4 misses 2 of 5 photos: coverage 0.6, above the default 0.5.
    const Fixture f(grid(3), 5, [](int p, std::uint32_t v) { return v != 4 || p >= 2; });
    EXPECT_EQ(f.run().samples, 0u);
    samples::PropagationOptions o;
    o.minCoverage = 0.7;
    const auto r = f.run(o);
    EXPECT_EQ(r.samples, 2u);  // exactly the two missing photos
    EXPECT_TRUE(r.borrowed[2].empty());
}

TEST(Propagation, OnlyNeighboursWithSimilarNormalsLend) {
    model::Mesh m = grid(3);
    // Every neighbour of the centre tilted 40° except vertex 5.
    const Eigen::Vector3f tilted(std::sin(0.698f), 0.0f, std::cos(0.698f));
    for (std::uint32_t v : {0u, 1u, 3u, 7u, 8u}) m.normals[v] = tilted;
    const Fixture f(std::move(m), 4, [](int, std::uint32_t v) { return v != 4; });
    const auto r = f.run();
    for (const auto& photo : r.borrowed)
        for (const auto& b : photo)
            if (b.vertex == 4) {
                EXPECT_EQ(b.origin, 5u);
            }
    // With vertex 5 tilted too, no neighbour is close enough, until the angle allows 40°.
    model::Mesh allTilted = f.mesh;
    allTilted.normals[5] = tilted;
    const Fixture g(std::move(allTilted), 4, [](int, std::uint32_t v) { return v != 4; });
    auto toCentre = [](const samples::Propagation& p) {
        std::size_t n = 0;
        for (const auto& photo : p.borrowed)
            for (const auto& b : photo) n += b.vertex == 4;
        return n;
    };
    EXPECT_EQ(toCentre(g.run()), 0u);
    samples::PropagationOptions wide;
    wide.maxNormalAngleDeg = 45;
    EXPECT_EQ(toCentre(g.run(wide)), 4u);
}

TEST(Propagation, TheChosenSampleSpreadsTheVertexsAnglesTheMost) {
    model::Mesh m = grid(3);
    // Neighbours tilted a little in different directions: their samples have different angles.
    for (std::uint32_t v : {0u, 1u, 3u, 5u, 7u, 8u}) {
        const float a = 0.9f * static_cast<float>(v);
        m.normals[v] = Eigen::Vector3f(0.25f * std::cos(a), 0.25f * std::sin(a), 1.0f).normalized();
    }
    // The centre has photos 0 and 1 of 6 (coverage 1/3) and borrows the other four.
    const Fixture f(std::move(m), 6, [](int p, std::uint32_t v) { return v != 4 || p < 2; });
    const auto r = f.run();
    EXPECT_EQ(r.samples, 4u);
    const auto& photos = f.samples.photos();
    const double mean = (sampleAngle(f.mesh, photos[0], 4) + sampleAngle(f.mesh, photos[1], 4)) / 2;
    for (int p = 2; p < 6; ++p) {
        ASSERT_EQ(r.borrowed[p].size(), 1u);
        std::uint32_t expected = 0;
        double best = -1;
        for (const auto* u = f.rings.begin(4); u != f.rings.end(4); ++u) {
            const double d = std::abs(sampleAngle(f.mesh, photos[p], *u) - mean);
            if (d > best) best = d, expected = *u;
        }
        EXPECT_EQ(r.borrowed[p][0].origin, expected) << "photo " << p;
    }
}

TEST(Propagation, SamplesTravelOverPassesAndKeepTheirOrigin) {
    // A 6 × 2 strip: only the first column measured anything.
    model::Mesh m;
    for (int x = 0; x < 6; ++x)
        for (int y = 0; y < 2; ++y) {
            m.positions.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
            m.normals.emplace_back(0.0f, 0.0f, 1.0f);
        }
    for (std::uint32_t x = 0; x + 1 < 6; ++x) {
        m.triangles.push_back({2 * x, 2 * x + 2, 2 * x + 3});
        m.triangles.push_back({2 * x, 2 * x + 3, 2 * x + 1});
    }
    const Fixture f(std::move(m), 3, [](int, std::uint32_t v) { return v < 2; });
    const auto r = f.run();
    EXPECT_TRUE(r.converged);
    EXPECT_EQ(r.receivers, 10u);
    EXPECT_GE(r.iterations, 5);
    for (const auto& photo : r.borrowed)
        for (const auto& b : photo) EXPECT_LT(b.origin, 2u) << "vertex " << b.vertex;
    samples::PropagationOptions once;
    once.maxIterations = 1;
    const auto first = f.run(once);
    EXPECT_FALSE(first.converged);
    EXPECT_EQ(first.receivers, 2u);  // only the second column
}

TEST(Propagation, BorrowedSamplesCountAndComeOutAgain) {
    const Fixture f(grid(3), 5, [](int, std::uint32_t v) { return v != 4; });
    const auto r = f.run();
    auto moments = samples::Moments::build(model::ReflectanceModel::CosCubic, f.mesh, f.samples, 1);
    const auto before = moments[4];
    EXPECT_EQ(moments.sampleCount(4), 0u);
    moments.addBorrowed(f.mesh, f.samples, r, +1.0);
    EXPECT_EQ(moments.sampleCount(4), 5u);
    EXPECT_EQ(moments.sampleCount(3), 5u);  // its own five, untouched
    moments.addBorrowed(f.mesh, f.samples, r, -1.0);
    EXPECT_EQ(moments.sampleCount(4), 0u);
    for (int k = 0; k < 7; ++k) EXPECT_NEAR(moments[4].s[k], before.s[k], 1e-12);

    samples::NormalEquations eq;
    eq.rebuild(model::ReflectanceModel::Hsh1, model::FitDomain::Linear, f.mesh, f.samples, 1);
    eq.addBorrowed(f.mesh, f.samples, r, +1.0);
    EXPECT_EQ(eq.sampleCount(4), 5u);
    // The borrowed colours are the origins': b_r of the constant term sums them.
    double expected = 0;
    for (std::size_t p = 0; p < r.borrowed.size(); ++p) {
        const auto& photo = f.samples.photos()[p];
        float phi[model::kMaxBasis];
        model::evaluateBasis(model::ReflectanceModel::Hsh1,
                             samples::basisInput(f.mesh, r.borrowed[p][0].origin, photo.cameraCenter(), photo.light()), phi);
        expected += phi[0] * photo.rgb()[photo.indexOf(r.borrowed[p][0].origin)][0] / 65535.0;
    }
    const int terms = eq.terms();
    EXPECT_NEAR(eq.row(4)[terms * (terms + 1) / 2], expected, 1e-9);
}

TEST(Propagation, LightsBehindTheSurfaceAreNotMissing) {
    // A grid tilted 70° about y: the lights from the −x side lie behind its surface, so no vertex
    // can have their samples; only photos that could reach a vertex count.
    model::Mesh m = grid(3);
    const Eigen::Vector3f tilted(std::sin(1.22f), 0.0f, std::cos(1.22f));
    for (auto& n : m.normals) n = tilted;
    auto reaches = [&](int p) { return tilted.dot(lightOf(p)) > 0.05f; };
    int behind = 0;
    for (int p = 0; p < 8; ++p) behind += !reaches(p);
    ASSERT_GE(behind, 3);
    const Fixture all(m, 8, [&](int p, std::uint32_t) { return reaches(p); });
    EXPECT_EQ(all.run().samples, 0u);
    // The centre misses all but one of the photos that reach it: it borrows exactly those.
    int first = -1, missing = 0;
    for (int p = 0; p < 8; ++p)
        if (reaches(p)) {
            if (first < 0) first = p;
            else ++missing;
        }
    const Fixture centre(m, 8, [&](int p, std::uint32_t v) { return reaches(p) && (v != 4 || p == first); });
    const auto r = centre.run();
    EXPECT_EQ(r.samples, static_cast<std::size_t>(missing));
    for (int p = 0; p < 8; ++p)
        EXPECT_TRUE(reaches(p) || r.borrowed[static_cast<std::size_t>(p)].empty()) << p;
}
