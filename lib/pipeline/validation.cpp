#include "pipeline/validation.h"

#include <cmath>

#include "io/image_io.h"
#include "model/color.h"
#include "model/light.h"
#include "pipeline/color_calibration.h"
#include "render/relight_renderer.h"
#include "samples/projection.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

// The pixels compared under ValidationOptions::allPixels: every `step`-th in both directions.
cv::Mat gridMask(int rows, int cols, int step) {
    cv::Mat mask(rows, cols, CV_8U, cv::Scalar(0));
    for (int y = 0; y < rows; y += step)
        for (int x = 0; x < cols; x += step) mask.at<std::uint8_t>(y, x) = 255;
    return mask;
}

// The render as a saved 8-bit sRGB image would give it back, in linear RGB.
void quantiseToSrgb8(cv::Mat& rgba) {
    for (int y = 0; y < rgba.rows; ++y) {
        auto* px = rgba.ptr<cv::Vec4f>(y);
        for (int x = 0; x < rgba.cols; ++x)
            for (int c = 0; c < 3; ++c)
                px[x][c] = model::srgbToLinear(std::round(model::linearToSrgb(px[x][c]) * 255.0f) / 255.0f);
    }
}

}  // namespace

Expected<ValidationReport> validate(const Session& session, const fit::FitResult& fit,
                                    const fs::path& errorMapFolder, const Job& job) {
    return validate(session, fit, errorMapFolder, ValidationOptions{}, job);
}

Expected<ValidationReport> validate(const Session& session, const fit::FitResult& fit,
                                    const fs::path& errorMapFolder, const ValidationOptions& options,
                                    const Job& job) {
    const auto& project = session.project();
    ValidationReport report;
    std::vector<const model::Photo*> controls;
    std::vector<std::size_t> unaligned(project.views.size(), 0);
    for (const auto& p : project.photos) {
        if (p.role != model::PhotoRole::Control || !model::hasUsableLight(p)) continue;
        if (session.viewAligned(p.view)) controls.push_back(&p);
        else ++unaligned[p.view];
    }
    for (std::size_t v = 0; v < unaligned.size(); ++v)
        if (unaligned[v])
            report.notes.push_back(session.unalignedNote(static_cast<int>(v), unaligned[v], "control"));
    if (controls.empty() && !report.notes.empty()) return fail("no control photo can be used: " + report.notes.front());
    if (controls.empty())
        return fail(ErrorCode::NotFound, "the project has no control photo with a light; add some as control photos");
    if (!errorMapFolder.empty()) {
        std::error_code ec;
        fs::create_directories(errorMapFolder, ec);
        if (ec) return fail(errorMapFolder.string() + ": cannot create the folder (" + ec.message() + ")");
    }
    render::RenderOptions ro;
    ro.ambient = project.settings.ambient;
    ro.shadowMapSize = project.settings.depthMapSize;
    const float saturation = static_cast<float>(project.settings.saturation);
    for (std::size_t i = 0; i < controls.size(); ++i) {
        job.checkCancelled();
        job.report(static_cast<double>(i) / controls.size(), "validating control photos");
        const model::Photo& p = *controls[i];
        auto photo = io::loadLinearImage(session.photoPath(p));
        if (!photo) return std::unexpected(photo.error());
        const auto& camera = project.views[p.view].camera;
        if (photo->rgb.cols != camera.width || photo->rgb.rows != camera.height)
            return fail(session.photoPath(p).string() + ": size differs from its view's camera");
        const Eigen::Vector3d light = *model::worldLight(project, p);
        auto rendered = session.renderRelit(fit, camera, light, ro, job);
        cv::Mat mask = rendered.modelled.clone();
        if (options.alsoModelledBy) {
            render::RenderOptions quick = ro;
            quick.shadows = false;  // only the coverage of the other fit matters
            mask &= session.renderRelit(*options.alsoModelledBy, camera, light, quick, job).modelled;
        }
        if (options.allPixels) {
            mask = gridMask(camera.height, camera.width, std::max(1, options.pixelStep));
            quantiseToSrgb8(rendered.rgba);
        }
        for (int y = 0; y < mask.rows; ++y) {
            const auto* px = photo->rgb.ptr<cv::Vec3f>(y);
            auto* m = mask.ptr<std::uint8_t>(y);
            for (int x = 0; x < mask.cols; ++x)
                if (!options.allPixels && (px[x][0] >= saturation || px[x][1] >= saturation || px[x][2] >= saturation))
                    m[x] = 0;
        }
        // The control photo in the same colours as the fit's samples (the view's correction).
        // Pixels the correction lifts above 1 are compared as the render shows them (clamped to
        // white); only those beyond what the samples can hold are left out, as the samples are.
        if (const auto& color = project.views[p.view].color) {
            cv::Mat outOfRange;
            const int e = samples::rangeExponentFor(*color, project.settings.saturation);
            applyColorCorrection(photo->rgb, *color, &outOfRange, static_cast<float>(1u << e));
            if (!options.allPixels) mask.setTo(0, outOfRange);
        }
        const auto cmp = render::compareImages(rendered.rgba, photo->rgb, mask);
        ControlResult r;
        r.photo = p.id;
        r.file = p.originalName;
        r.psnrSrgb = cmp.psnrSrgb;
        r.psnrLinear = cmp.psnrLinear;
        r.rmseLinear = cmp.rmseLinear;
        r.rmseSrgb = cmp.rmseSrgb;
        r.pixels = cmp.pixels;
        if (!errorMapFolder.empty()) {
            r.errorMap = errorMapFolder / ("error_photo_" + std::to_string(p.id) + ".png");
            if (auto st = io::writePng8(r.errorMap, cmp.errorMap); !st) return std::unexpected(st.error());
        }
        report.photos.push_back(r);
    }
    for (const auto& r : report.photos) {
        report.meanPsnrSrgb += r.psnrSrgb / report.photos.size();
        report.meanPsnrLinear += r.psnrLinear / report.photos.size();
        report.meanRmseLinear += r.rmseLinear / report.photos.size();
        report.meanRmseSrgb += r.rmseSrgb / report.photos.size();
    }
    job.report(1.0, "validating control photos");
    return report;
}

}  // namespace relume::pipeline
