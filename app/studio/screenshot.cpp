#include "screenshot.h"

#include <QCoreApplication>
#include <QImage>
#include <QTimer>
#include <cstdio>

namespace relume::studio {

ScreenshotRun::ScreenshotRun(StudioOptions options, QObject* parent) : QObject(parent), m_options(std::move(options)) {
    connect(&m_engine, &Engine::finished, this, &ScreenshotRun::onOpened);
    connect(&m_engine, &Engine::notice, this, [](int severity, const QString& text) {
        if (severity > 0) std::fprintf(stderr, "relume-studio: %s\n", text.toLocal8Bit().constData());
    });
    connect(&m_viewport, &Viewport::notice, this, [](int, const QString& text) {
        std::fprintf(stderr, "relume-studio: %s\n", text.toLocal8Bit().constData());
    });
    connect(&m_engine, &Engine::gapsReady, this, [this](std::shared_ptr<const VertexGaps> gaps) {
        m_viewport.setGaps(gaps->gapDeg);
    });
    connect(&m_engine, &Engine::validationReady, this, [this](const QVector<ControlFigure>& photos, double) {
        auto p = m_engine.board()->project();
        for (const auto& c : photos)
            if (const auto* photo = p->project.findPhoto(c.photo); photo && photo->view == m_view) {
                m_viewport.setErrorMap(QImage(c.errorMap));
                break;
            }
    });
}

void ScreenshotRun::start() { m_engine.open(m_options.project, false); }

void ScreenshotRun::failWith(const QString& message) {
    std::fprintf(stderr, "relume-studio: %s\n", message.toLocal8Bit().constData());
    QCoreApplication::exit(1);
}

void ScreenshotRun::onOpened(const QString& what, bool ok, const QString& message) {
    if (!ok) return failWith(what + ": " + message);
    if (m_waiting) {
        m_waiting = false;
        return draw();
    }
    if (what != "open") return;
    auto snapshot = m_engine.board()->project();
    const auto& views = snapshot->project.views;
    if (views.empty()) return failWith(m_options.project + " has no view to draw from: add one (relume add-view)");
    if (!m_options.view.isEmpty()) {
        bool isIndex = false;
        const int index = m_options.view.toInt(&isIndex);
        m_view = -1;
        for (std::size_t i = 0; i < views.size(); ++i)
            if (QString::fromStdString(views[i].name) == m_options.view) m_view = static_cast<int>(i);
        if (m_view < 0 && isIndex && index >= 0 && index < static_cast<int>(views.size())) m_view = index;
        if (m_view < 0) return failWith("no view \"" + m_options.view + "\" in " + m_options.project);
    }
    if (!m_engine.board()->model()) return failWith("nothing to draw: the project has no fit photo with a light yet");
    const model::Camera& camera = views[static_cast<std::size_t>(m_view)].camera;
    const qreal dpr = m_viewport.devicePixelRatioF();
    m_viewport.setFixedSize(static_cast<int>(camera.width / dpr), static_cast<int>(camera.height / dpr));
    m_viewport.setCpuOnly(m_options.cpu);
    m_viewport.show();
    m_viewport.setMesh(m_engine.mesh());
    m_viewport.setModel(m_engine.board()->model());
    m_viewport.setSettings({snapshot->project.settings.ambient, snapshot->project.settings.depthMapSize, true});
    m_viewport.snapToView(camera, {});
    m_viewport.setLight(m_options.light.value_or(Eigen::Vector3d::UnitZ()), camera);
    m_viewport.setMode(m_options.mode);
    if (m_options.mode == DisplayMode::CoverageGap) {
        m_waiting = true;
        m_engine.computeGaps(m_view);
    } else if (m_options.mode == DisplayMode::ControlError) {
        m_waiting = true;
        m_engine.validate();
    } else {
        QTimer::singleShot(0, this, &ScreenshotRun::draw);
    }
}

void ScreenshotRun::draw() {
    const model::Camera& camera = m_engine.board()->project()->project.views[static_cast<std::size_t>(m_view)].camera;
    m_viewport.invalidate();
    const QImage frame = m_viewport.grabFramebuffer();
    if (frame.width() != camera.width || frame.height() != camera.height)
        return failWith(QString("the viewport came out %1×%2, not the view's %3×%4 (a scaled display?)")
                            .arg(frame.width()).arg(frame.height()).arg(camera.width).arg(camera.height));
    if (!frame.save(m_options.screenshot, "PNG")) return failWith("cannot write " + m_options.screenshot);
    std::printf("wrote %s (%d×%d, %s, drawn by the %s renderer in %.1f ms)\n", m_options.screenshot.toLocal8Bit().constData(),
                frame.width(), frame.height(), modeName(m_options.mode), m_viewport.renderer().toLocal8Bit().constData(),
                m_viewport.lastFrameMs());
    QCoreApplication::exit(0);
}

}  // namespace relume::studio
