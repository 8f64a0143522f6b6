// The next-light suggestion (METHOD.md "Coverage and the next light") on an icosphere whose
// samples come from lights bunched on one side: with either measure the suggestion must point away
// from them, score more than re-taking a used light, and ranking candidates must put the used ones
// last; the light measure's score is the mean angle gained over the vertices a light reaches.
#include <gtest/gtest.h>

#include <numbers>

#include "model/light.h"
#include "suggest/next_light.h"
#include "synth/shapes.h"

namespace relume {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Scene {
    model::Mesh mesh = synth::makeIcosphere(4);
    model::Camera camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, 640, 480, 30, 0.8);
    samples::SampleStore store{mesh.vertexCount()};
    std::vector<Eigen::Vector3d> lights;  // world

    // A photo from the camera with light `lp` (view frame): every vertex it lights and sees.
    void addPhoto(const Eigen::Vector3d& lp) {
        const Eigen::Vector3d world = model::lpToWorld(lp.normalized(), camera);
        lights.push_back(world);
        const Eigen::Vector3f l = world.cast<float>(), c = camera.center().cast<float>();
        samples::PhotoSamples ps(static_cast<int>(lights.size()), mesh.vertexCount(), c, l);
        for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
            const Eigen::Vector3f& n = mesh.normals[v];
            if (n.dot(l) > 0.05f && n.dot((c - mesh.positions[v]).normalized()) > 0.2f) ps.append(v, {30000, 30000, 30000});
        }
        ps.finish();
        store.add(std::move(ps));
    }
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// Five lights within 20° of each other, up and to the left of the camera.
Scene bunchedScene() {
    Scene s;
    for (const Eigen::Vector3d& lp : {Eigen::Vector3d(-0.6, 0.5, 0.62), Eigen::Vector3d(-0.5, 0.6, 0.62),
                                     Eigen::Vector3d(-0.7, 0.4, 0.6), Eigen::Vector3d(-0.55, 0.45, 0.7),
                                     Eigen::Vector3d(-0.65, 0.55, 0.52)})
        s.addPhoto(lp);
    return s;
}

class NextLightMeasures : public ::testing::TestWithParam<suggest::SuggestMeasure> {
protected:
    suggest::SuggestOptions options() const {
        suggest::SuggestOptions o;
        o.measure = GetParam();
        return o;
    }
};

INSTANTIATE_TEST_SUITE_P(Both, NextLightMeasures,
                         ::testing::Values(suggest::SuggestMeasure::LightAngle, suggest::SuggestMeasure::Reflection),
                         [](const auto& param) {
                             return std::string(param.param == suggest::SuggestMeasure::LightAngle ? "Light" : "Reflection");
                         });

TEST_P(NextLightMeasures, PointsAwayFromTheLightsAlreadyTakenAndBeatsRetakingOne) {
    const Scene s = bunchedScene();
    auto result = suggest::suggestLights(s.mesh, s.store, s.camera, options());
    ASSERT_TRUE(result) << result.error().message;
    ASSERT_FALSE(result->ranked.empty());
    EXPECT_GT(result->visible, 500u);
    const auto& best = result->ranked.front();
    for (const auto& l : s.lights) EXPECT_GT(angleDeg(best.light.world, l), 40.0) << "too close to a light already taken";
    for (std::size_t i = 1; i < result->ranked.size(); ++i) EXPECT_GE(best.score, result->ranked[i].score);
    // Simulating a used light: its samples would duplicate existing ones.
    auto retake = suggest::suggestLights(s.mesh, s.store, s.camera, options(),
                                         std::vector<suggest::Candidate>{{s.lights[0], "used", 0}});
    ASSERT_TRUE(retake) << retake.error().message;
    EXPECT_GT(best.score, 5.0 * retake->ranked.front().score);
    EXPECT_GT(best.meanGainDeg, 5.0);
}

TEST_P(NextLightMeasures, RanksCandidatesUsedOnesLast) {
    const Scene s = bunchedScene();
    std::vector<suggest::Candidate> dome;
    int index = 0;
    for (int e = 20; e <= 80; e += 20)
        for (int a = 0; a < 360; a += 45) {
            const Eigen::Vector3d lp(std::cos(a * kDeg) * std::cos(e * kDeg), std::sin(a * kDeg) * std::cos(e * kDeg),
                                     std::sin(e * kDeg));
            dome.push_back({model::lpToWorld(lp, s.camera), "dome" + std::to_string(index), index});
            ++index;
        }
    dome.push_back({s.lights[2], "used", index});
    auto result = suggest::suggestLights(s.mesh, s.store, s.camera, options(), dome);
    ASSERT_TRUE(result) << result.error().message;
    ASSERT_EQ(result->ranked.size(), dome.size());
    EXPECT_EQ(result->ranked.back().light.name, "used");
    EXPECT_GE(result->ranked.front().light.index, 0);
    EXPECT_GT(angleDeg(result->ranked.front().light.world, s.lights[0]), 40.0);
}

// One photo: a candidate 30° from its light gains 30° at every vertex both lights reach, and the whole
// hemisphere radius, 90°, where only the candidate reaches; the score is the mean over the vertices
// it lights, the expected gain the sum over the visible ones.
TEST(NextLight, TheLightMeasureScoresTheMeanAngleGained) {
    Scene s;
    const Eigen::Vector3d first(0.0, 0.0, 1.0);
    s.addPhoto(first);
    const double tilt = 30 * kDeg;
    const Eigen::Vector3d candidateLp(std::sin(tilt), 0.0, std::cos(tilt));
    const Eigen::Vector3d candidate = model::lpToWorld(candidateLp, s.camera);
    auto result = suggest::suggestLights(s.mesh, s.store, s.camera, {},
                                         std::vector<suggest::Candidate>{{candidate, "tilted", 0}});
    ASSERT_TRUE(result) << result.error().message;
    const Eigen::Vector3f l0 = s.lights[0].cast<float>(), l1 = candidate.cast<float>(), c = s.camera.center().cast<float>();
    double sum = 0;
    std::size_t lit = 0, visible = 0;
    for (std::uint32_t v = 0; v < s.mesh.vertexCount(); ++v) {
        const Eigen::Vector3f& n = s.mesh.normals[v];
        if (!(n.dot((c - s.mesh.positions[v]).normalized()) > 0.2f)) continue;
        ++visible;
        if (!(n.dot(l1) > 0.05f)) continue;
        ++lit;
        sum += n.dot(l0) > 0.05f ? tilt : std::numbers::pi / 2;
    }
    ASSERT_GT(lit, 500u);
    const auto& scored = result->ranked.front();
    EXPECT_NEAR(static_cast<double>(result->visible), static_cast<double>(visible), 0.01 * visible);
    EXPECT_NEAR(static_cast<double>(scored.lit), static_cast<double>(lit), 0.01 * lit);
    EXPECT_NEAR(scored.score, sum / lit, 0.01 * sum / lit);
    EXPECT_NEAR(scored.meanGainDeg, sum / visible / kDeg, 0.02 * sum / visible / kDeg);
}

TEST(NextLight, WorksFromNoSampleAtAllAndRefusesAViewSeeingNothing) {
    Scene s;
    auto first = suggest::suggestLights(s.mesh, s.store, s.camera);
    ASSERT_TRUE(first) << first.error().message;
    EXPECT_FALSE(first->ranked.empty());
    EXPECT_GT(first->meanGapDeg, 45.0);  // every gap is the whole range
    const model::Camera away = synth::lookAtCamera({0, 0, 5}, {0, 0, 10}, {0, 1, 0}, 640, 480, 30);  // looks away
    auto none = suggest::suggestLights(s.mesh, s.store, away);
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("no vertex of the mesh is visible from the view"), std::string::npos);
}

}  // namespace
}  // namespace relume

// A lamp in the hand reaches the camera's side above the table: with the limit every suggestion
// lies at or above it (those the vertices ask for below it moved up, and counted); without it the
// same scene asks for lights behind the object. Candidates below the limit are left out.
namespace relume {
namespace {

TEST(NextLightReach, SuggestionsStayAboveTheLowestElevationALampReaches) {
    const Scene s = bunchedScene();
    suggest::SuggestOptions free;
    free.spreadCandidates = 0;  // the voted bins alone: where the vertices' gaps point
    auto unlimited = suggest::suggestLights(s.mesh, s.store, s.camera, free);
    ASSERT_TRUE(unlimited) << unlimited.error().message;
    double lowest = 90;
    for (const auto& r : unlimited->ranked)
        lowest = std::min(lowest, model::azimuthElevation(model::worldToLp(r.light.world, s.camera)).elevationDeg);
    EXPECT_LT(lowest, 10.0) << "the scene must ask for lights a lamp cannot reach";

    suggest::SuggestOptions reach = free;
    reach.minElevationDeg = 10;
    auto limited = suggest::suggestLights(s.mesh, s.store, s.camera, reach);
    ASSERT_TRUE(limited) << limited.error().message;
    ASSERT_FALSE(limited->ranked.empty());
    EXPECT_GT(limited->movedUp, 0u);
    for (const auto& r : limited->ranked)
        EXPECT_GE(model::azimuthElevation(model::worldToLp(r.light.world, s.camera)).elevationDeg, 10.0 - 1e-6);

    const std::vector<suggest::Candidate> candidates = {
        {model::lpToWorld(Eigen::Vector3d(0.99, 0, 0.1).normalized(), s.camera), "low", 0},
        {model::lpToWorld(Eigen::Vector3d(0.6, -0.3, 0.7).normalized(), s.camera), "high", 1}};
    auto ranked = suggest::suggestLights(s.mesh, s.store, s.camera, reach, candidates);
    ASSERT_TRUE(ranked) << ranked.error().message;
    EXPECT_EQ(ranked->leftOut, 1u);
    ASSERT_EQ(ranked->ranked.size(), 1u);
    EXPECT_EQ(ranked->ranked.front().light.name, "high");
}

// The coverage measure: free suggestions above the limit, and every candidate given ranked (the
// quick first ranking only thins the spread directions and voted bins).
TEST(NextLightReach, TheCoverageMeasureRanksEveryCandidateGiven) {
    const Scene s = bunchedScene();
    suggest::SuggestOptions o;
    o.measure = suggest::SuggestMeasure::Coverage;
    o.minElevationDeg = 10;
    auto free = suggest::suggestLights(s.mesh, s.store, s.camera, o);
    ASSERT_TRUE(free) << free.error().message;
    EXPECT_EQ(free->ranked.size(), static_cast<std::size_t>(o.representatives));
    for (const auto& r : free->ranked)
        EXPECT_GE(model::azimuthElevation(model::worldToLp(r.light.world, s.camera)).elevationDeg, 10.0 - 1e-6);
    for (const auto& l : s.lights) EXPECT_GT(angleDeg(free->ranked.front().light.world, l), 30.0);
    std::vector<suggest::Candidate> dome;
    for (int i = 0; i < 14; ++i) {
        const double a = 2 * std::numbers::pi * i / 14;
        dome.push_back({model::lpToWorld(Eigen::Vector3d(0.6 * std::cos(a), 0.6 * std::sin(a), 0.8), s.camera),
                        "dome " + std::to_string(i), i});
    }
    auto ranked = suggest::suggestLights(s.mesh, s.store, s.camera, o, dome);
    ASSERT_TRUE(ranked) << ranked.error().message;
    EXPECT_EQ(ranked->ranked.size(), dome.size());
}

}  // namespace
}  // namespace relume
