// Session: colour calibration of a view from a chart photo (docs/method.md "Colour calibration").
#include "io/atomic_file.h"
#include "io/image_io.h"
#include "pipeline/session.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

// The chart photo must show what the view's camera sees: same size (a chart photo of another
// view or camera is the usual mistake).
Status checkChartSize(const fs::path& file, const cv::Mat& image, const model::View& view) {
    if (image.cols != view.camera.width || image.rows != view.camera.height)
        return fail(file.string() + " is " + std::to_string(image.cols) + "×" + std::to_string(image.rows) +
                    " but view \"" + view.name + "\" has " + std::to_string(view.camera.width) + "×" +
                    std::to_string(view.camera.height) +
                    " photos: a chart photo must come from the view's own camera (a photo of another view?)");
    return {};
}

}  // namespace

Expected<ColorReport> Session::calibrateColor(int view, const ViewColorRequest& request, const Job& outer) {
    const Job job = withProgressEvents(outer);
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size()) return fail("no view " + std::to_string(view));
    const model::View& v = m_project.views[view];
    if (request.photoId.has_value() == request.file.has_value())
        return fail("give the chart photo either as a photo of the project or as a file, not both");
    fs::path chartPath;
    int chartPhoto = 0;
    if (request.photoId) {
        const model::Photo* p = m_project.findPhoto(*request.photoId);
        if (!p) return fail("no photo " + std::to_string(*request.photoId) + " in the project");
        if (p->view != view)
            return fail("photo " + std::to_string(p->id) + " belongs to view \"" + m_project.views[p->view].name +
                        "\", not \"" + v.name + "\": a chart corrects the photos of its own view (calibrate view \"" +
                        m_project.views[p->view].name + "\" with it)");
        chartPath = photoPath(*p);
        chartPhoto = p->id;
    } else {
        chartPath = *request.file;
    }
    // Read once: checked here, then measured.
    auto image = io::loadLinearImage(chartPath);
    if (!image) return std::unexpected(image.error());
    if (!request.photoId)
        if (auto st = checkChartSize(chartPath, image->rgb, v); !st) return std::unexpected(st.error());

    auto report = calibrateFromImage(image->rgb, chartPath, request.color, job);
    if (!report) return std::unexpected(report.error());

    model::ColorCorrection correction = report->fit.correction;
    correction.chartPhoto = chartPhoto;
    correction.maskChart = request.maskChart.value_or(chartPhoto != 0);
    for (int k = 0; k < 4; ++k) correction.chartCorners[k] = report->chart.corners[k].cast<float>();

    if (!writable())  // before copying the chart in
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to change it");
    // A separate chart photo is kept in the project, so the correction can be checked later.
    fs::path copied;
    if (chartPhoto == 0) {
        // A fresh name: an earlier correction's chart copy is never overwritten.
        const std::string stem = "view" + std::to_string(view) + "_" + chartPath.stem().string();
        fs::path relative = fs::path("charts") / (stem + chartPath.extension().string());
        for (int k = 2; fs::exists(m_folder / relative); ++k)
            relative = fs::path("charts") / (stem + "_" + std::to_string(k) + chartPath.extension().string());
        copied = m_folder / relative;
        std::error_code ec;
        fs::create_directories(copied.parent_path(), ec);
        if (ec) return fail(copied.parent_path().string() + ": cannot create the folder (" + ec.message() + ")");
        if (auto st = io::copyFileAtomic(chartPath, copied); !st) return std::unexpected(st.error());
        correction.chartFile = relative.generic_string();
    } else {
        correction.chartFile = m_project.findPhoto(chartPhoto)->file;
    }

    model::Project after = m_project;
    after.views[view].color = correction;
    Change change{"colour", "view \"" + v.name + "\": colour correction from " + correction.chartFile,
                  {{"view", v.name}, {"chart", correction.chartFile}}};
    if (!copied.empty()) change.added.push_back(correction.chartFile);  // removed again on failure
    change.events.push_back(ColorCalibrated{view, false, correction.deltaEBefore, correction.deltaEAfter});
    if (auto st = commit(std::move(after), std::move(change)); !st) return std::unexpected(st.error());
    dropSamplesOfView(view);
    report->fit.correction = correction;
    return report;
}

Status Session::clearColor(int view) {
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size()) return fail("no view " + std::to_string(view));
    model::View& v = m_project.views[view];
    if (!v.color) return {};
    model::Project after = m_project;
    after.views[view].color.reset();
    Change change{"colour clear", "view \"" + v.name + "\": colour correction cleared", {{"view", v.name}}};
    change.events.push_back(ColorCalibrated{view, true, 0, 0});
    if (auto st = commit(std::move(after), std::move(change)); !st) return st;
    dropSamplesOfView(view);
    return {};
}

}  // namespace relume::pipeline
