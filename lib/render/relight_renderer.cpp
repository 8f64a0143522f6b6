#include "render/relight_renderer.h"

#include <algorithm>
#include <optional>

#include "base/parallel.h"
#include "model/tangent_frame.h"
#include "raster/surface_hit.h"
#include "raster/views.h"
#include "samples/sample_store.h"

namespace relume::render {

RenderResult renderRelit(const model::Mesh& mesh, const fit::FitResult& fit,
                         const model::Camera& camera, const Eigen::Vector3d& light,
                         const RenderOptions& options, const Job& job) {
    const int threads = job.threads();
    const Eigen::Vector3f l = light.cast<float>().normalized();
    job.report(0.0, "rendering");
    const raster::SurfaceCaster caster(mesh, camera, threads, raster::kSamplingSlack);
    std::optional<raster::ShadowMap> shadow;
    // Models that fit shadowing themselves are rendered as fitted, without shadow tests.
    const bool fitsShadows = model::modelInfo(fit.model).fitsShadows;
    if (options.shadows && !fitsShadows) shadow.emplace(mesh, l, options.shadowMapSize, threads);
    job.checkCancelled();

    RenderResult out;
    out.rgba = cv::Mat(camera.height, camera.width, CV_32FC4, cv::Scalar(0, 0, 0, 0));
    out.modelled = cv::Mat(camera.height, camera.width, CV_8U, cv::Scalar(0));
    const Eigen::Vector3f center = camera.center().cast<float>();
    const float ambient = static_cast<float>(options.ambient);
    const int floats = model::modelInfo(fit.model).floats();

    parallelRanges(static_cast<std::size_t>(camera.height), threads, [&](std::size_t y0, std::size_t y1) {
        for (int y = static_cast<int>(y0); y < static_cast<int>(y1); ++y) {
            auto* row = out.rgba.ptr<cv::Vec4f>(y);
            auto* modelled = out.modelled.ptr<std::uint8_t>(y);
            for (int x = 0; x < camera.width; ++x) {
                const auto hit = caster.hit(x, y);
                if (!hit) continue;
                const auto& tri = mesh.triangles[hit->triangle];
                Eigen::Vector3f n = Eigen::Vector3f::Zero(), frameNormal = Eigen::Vector3f::Zero();
                model::Coefficients c{};
                float observedWeight = 0;
                for (int k = 0; k < 3; ++k) {
                    const float b = hit->bary[k];
                    n += b * mesh.normals[tri[k]];
                    frameNormal += b * mesh.frameNormal(tri[k]);
                    if (fit.state[tri[k]] == fit::VertexState::Unobserved) continue;
                    observedWeight += b;
                    for (int i = 0; i < floats; ++i)
                        c[i] += b * fit.coefficients[tri[k]][i];
                }
                const bool anyObserved = fit.state[tri[0]] != fit::VertexState::Unobserved ||
                                         fit.state[tri[1]] != fit::VertexState::Unobserved ||
                                         fit.state[tri[2]] != fit::VertexState::Unobserved;
                if (!anyObserved) {
                    const auto& w = options.unobservedColour;
                    row[x] = cv::Vec4f(w[0], w[1], w[2], 1.0f);
                    continue;
                }
                // Vertices without samples drop out: renormalise over the observed ones.
                const float inv = observedWeight > 0 ? 1.0f / observedWeight : 1.0f;
                for (auto& v : c) v *= inv;
                n.normalize();
                const Eigen::Vector3f e = (center - hit->point).normalized();
                const Eigen::Vector3f local = model::tangentFrame(frameNormal.normalized()).local(l);
                const model::BasisInput in{local.x(), local.y(), local.z(), samples::reflectedDotEye(n, l, e), n.dot(l)};
                const bool lit = fitsShadows || (in.nl > 0 && (!shadow || shadow->unoccluded(hit->point, n)));
                const auto* learned = fit.learned.get();
                const auto rgb = lit ? model::evaluateLinear(fit.model, fit.domain, c, in, false, 1.0f, learned)
                                     : model::evaluateLinear(fit.model, fit.domain, c, in, true, ambient, learned);
                row[x] = cv::Vec4f(rgb[0], rgb[1], rgb[2], 1.0f);
                const bool allObserved = fit.state[tri[0]] != fit::VertexState::Unobserved &&
                                         fit.state[tri[1]] != fit::VertexState::Unobserved &&
                                         fit.state[tri[2]] != fit::VertexState::Unobserved;
                if (allObserved) modelled[x] = 255;
            }
        }
    });
    job.report(1.0, "rendering");
    return out;
}

}  // namespace relume::render
