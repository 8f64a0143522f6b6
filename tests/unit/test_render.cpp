#include <gtest/gtest.h>

#include "render/error_map.h"
#include "render/relight_renderer.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

using namespace relume;

TEST(Render, ReproducesTheMaterialItWasGiven) {
    // Rendering per-vertex coefficients equal to a CoefficientMaterial gives the synthetic photo
    // (both renderers share the geometry path; the relighting renderer adds the shadow test).
    const auto mesh = synth::makeIcosphere(4);
    const auto cam = synth::lookAtCamera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 200, 160, 40);
    const auto material = synth::CoefficientMaterial::smooth(mesh, model::ReflectanceModel::CosCubic);
    fit::FitResult fit;
    fit.model = model::ReflectanceModel::CosCubic;
    fit.coefficients = material.coefficients();
    fit.state.assign(mesh.vertexCount(), fit::VertexState::Fitted);
    const Eigen::Vector3d light = Eigen::Vector3d(-0.4, 0.3, 0.85).normalized();
    const auto r = render::renderRelit(mesh, fit, cam, light);
    const cv::Mat photo = synth::renderSyntheticPhoto(mesh, material, cam, light);
    const auto cmp = render::compareImages(r.rgba, photo, r.modelled);
    EXPECT_GT(cmp.pixels, 10000u);
    EXPECT_GT(cmp.psnrLinear, 60.0);
    EXPECT_EQ(r.rgba.at<cv::Vec4f>(0, 0)[3], 0.0f);      // off the mesh
    EXPECT_EQ(r.rgba.at<cv::Vec4f>(80, 100)[3], 1.0f);   // on it
}

TEST(Render, UnobservedVerticesShowTheWarningColour) {
    const auto mesh = synth::makeIcosphere(2);
    const auto cam = synth::lookAtCamera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 64, 64, 40);
    fit::FitResult fit;
    fit.coefficients.assign(mesh.vertexCount(), model::Coefficients{});
    fit.state.assign(mesh.vertexCount(), fit::VertexState::Unobserved);
    const auto r = render::renderRelit(mesh, fit, cam, {0, 0, 1});
    const auto px = r.rgba.at<cv::Vec4f>(32, 32);
    EXPECT_EQ(px, cv::Vec4f(1, 0, 1, 1));
    EXPECT_EQ(r.modelled.at<std::uint8_t>(32, 32), 0);
}

TEST(ErrorMap, FiguresAndFixedScale) {
    cv::Mat photo(10, 10, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
    cv::Mat render = photo.clone();
    render.at<cv::Vec3f>(0, 0) = cv::Vec3f(0.6f, 0.5f, 0.5f);
    cv::Mat mask(10, 10, CV_8U, cv::Scalar(255));
    mask.at<std::uint8_t>(9, 9) = 0;
    const auto cmp = render::compareImages(render, photo, mask);
    EXPECT_EQ(cmp.pixels, 99u);
    EXPECT_NEAR(cmp.rmseLinear, std::sqrt(0.01 / (3 * 99)), 1e-7);  // 0.6f − 0.5f in float
    EXPECT_NEAR(cmp.psnrLinear, 20 * std::log10(1 / cmp.rmseLinear), 1e-9);
    EXPECT_EQ(cmp.errorMap.at<cv::Vec3b>(5, 5), cv::Vec3b(144, 238, 144));  // zero error: light green
    // 0.1 linear on one channel at 0.5 = 0.036 sRGB RMS over channels: between green and yellow.
    const auto hot = cmp.errorMap.at<cv::Vec3b>(0, 0);
    EXPECT_NEAR(hot[0], 144 + 0.72 * 111, 2);
    EXPECT_NEAR(hot[2], 144 * 0.28, 2);
}
