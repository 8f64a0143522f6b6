#include "viewport/viewport.h"

#include <QElapsedTimer>
#include <QMouseEvent>
#include <QOpenGLContext>
#include <QPainter>
#include <QWheelEvent>
#include <cmath>
#include <cstring>

#include "io/image_io.h"
#include "model/light.h"
#include "render/relight_renderer.h"
#include "viewport/widget_gl_context.h"

namespace relume::studio {
namespace {

constexpr float kBackground[3] = {0.16f, 0.17f, 0.19f};  // sRGB, the window's dark grey

// OpenCV camera (x right, y down, z forward) to GL clip space, pixel centres as the renderer's.
QMatrix4x4 clipFromCamera(const model::Camera& c, float nearZ, float farZ) {
    QMatrix4x4 projection(static_cast<float>(2 * c.fx / c.width), 0, static_cast<float>(2 * (c.cx + 0.5) / c.width - 1), 0,
                          0, static_cast<float>(-2 * c.fy / c.height), static_cast<float>(1 - 2 * (c.cy + 0.5) / c.height), 0,
                          0, 0, (farZ + nearZ) / (farZ - nearZ), -2 * farZ * nearZ / (farZ - nearZ),
                          0, 0, 1, 0);
    QMatrix4x4 pose;
    for (int r = 0; r < 3; ++r) {
        for (int k = 0; k < 3; ++k) pose(r, k) = static_cast<float>(c.R(r, k));
        pose(r, 3) = static_cast<float>(c.t(r));
    }
    return projection * pose;
}

QImage toQImage(const cv::Mat& rgba8) {
    QImage image(rgba8.cols, rgba8.rows, QImage::Format_RGBA8888);
    for (int y = 0; y < rgba8.rows; ++y) std::memcpy(image.scanLine(y), rgba8.ptr(y), static_cast<std::size_t>(rgba8.cols) * 4);
    return image;
}

}  // namespace

Viewport::Viewport(QWidget* parent) : QOpenGLWidget(parent) {
    QSurfaceFormat f = format();
    f.setVersion(4, 3);
    f.setProfile(QSurfaceFormat::CoreProfile);
    setFormat(f);
    setMinimumSize(320, 240);
    setFocusPolicy(Qt::StrongFocus);
}

Viewport::~Viewport() {
    // The base class destroys the context after this destructor: no slot of ours may run then.
    if (context()) disconnect(context(), nullptr, this, nullptr);
    releaseGl();
}

void Viewport::releaseGl() {
    if (!m_glReady) return;
    makeCurrent();
    m_frame.reset();
    m_renderer.reset();
    glDeleteVertexArrays(1, &m_emptyVao);
    glDeleteVertexArrays(1, &m_meshVao);
    for (GLuint* b : {&m_positionVbo, &m_colourVbo, &m_indexVbo}) glDeleteBuffers(1, b);
    glDeleteTextures(1, &m_photoTexture);
    m_relitProgram.reset();
    m_colourProgram.reset();
    m_photoProgram.reset();
    m_emptyVao = m_meshVao = m_positionVbo = m_colourVbo = m_indexVbo = m_photoTexture = 0;
    m_uploadedMesh = nullptr;
    m_uploadedImageKey = 0;
    m_gpuContext.reset();
    doneCurrent();
    m_glReady = false;
}

void Viewport::initializeGL() {
    connect(context(), &QOpenGLContext::aboutToBeDestroyed, this, &Viewport::releaseGl, Qt::UniqueConnection);
    const QSurfaceFormat got = context()->format();
    const bool core43 = got.profile() == QSurfaceFormat::CoreProfile &&
                        std::make_pair(got.majorVersion(), got.minorVersion()) >= std::make_pair(4, 3);
    if (!core43 || !initializeOpenGLFunctions()) {
        emit notice(1, QString("the display gives OpenGL %1.%2, not the 4.3 core profile the GPU viewport needs: the "
                               "model is drawn by the CPU renderer (slower), relit only")
                           .arg(got.majorVersion()).arg(got.minorVersion()));
        return;
    }
    m_glReady = true;
    const auto build = [this](std::unique_ptr<QOpenGLShaderProgram>& p, const char* vert, const char* frag) {
        p = std::make_unique<QOpenGLShaderProgram>();
        if (!p->addShaderFromSourceFile(QOpenGLShader::Vertex, vert) ||
            !p->addShaderFromSourceFile(QOpenGLShader::Fragment, frag) || !p->link()) {
            emit notice(2, "internal: a viewport shader does not compile: " + p->log());
            return false;
        }
        return true;
    };
    bool ok = build(m_relitProgram, ":/studio/shaders/frame.vert", ":/studio/shaders/relit_frame.frag");
    ok = build(m_colourProgram, ":/studio/shaders/vertex_colour.vert", ":/studio/shaders/vertex_colour.frag") && ok;
    ok = build(m_photoProgram, ":/studio/shaders/photo.vert", ":/studio/shaders/photo.frag") && ok;
    m_shadersOk = ok;
    glGenVertexArrays(1, &m_emptyVao);
    glGenVertexArrays(1, &m_meshVao);
    glGenBuffers(1, &m_positionVbo);
    glGenBuffers(1, &m_colourVbo);
    glGenBuffers(1, &m_indexVbo);
    glGenTextures(1, &m_photoTexture);
    m_gpuContext = std::make_unique<WidgetGlContext>(*this);
    auto renderer = render::GpuRelightRenderer::create(*m_gpuContext);
    if (!renderer) {
        emit notice(1, "the GPU renderer is not available (" + QString::fromStdString(renderer.error().message) +
                           "): the CPU renderer draws the model");
    } else {
        m_renderer = std::move(*renderer);
    }
    m_useGpu = ok && m_renderer && !m_cpuOnly;
}

void Viewport::setCpuOnly(bool cpu) {
    m_cpuOnly = cpu;
    m_useGpu = m_glReady && m_shadersOk && m_renderer && !cpu;
    invalidate();
}

void Viewport::setMesh(std::shared_ptr<const model::Mesh> mesh) {
    m_mesh = std::move(mesh);
    m_coloursDirty = true;
    invalidate();
}

void Viewport::setModel(std::shared_ptr<const pipeline::ModelSnapshot> model) {
    m_model = std::move(model);
    m_coloursDirty = true;
    invalidate();
}

void Viewport::setSettings(const ViewportSettings& settings) {
    m_settings = settings;
    invalidate();
}

void Viewport::setLight(const Eigen::Vector3d& lightLp, const model::Camera& viewCamera) {
    m_lightLp = lightLp.normalized();
    m_lightFrame = viewCamera;
    invalidate();
}

Eigen::Vector3d Viewport::lightWorld() const {
    return m_lightFrame.width > 0 ? model::lpToWorld(m_lightLp, m_lightFrame) : model::lpToWorld(m_lightLp, camera());
}

void Viewport::setMode(DisplayMode mode) {
    m_mode = mode;
    m_coloursDirty = true;
    invalidate();
}

void Viewport::setGaps(std::vector<float> gapDeg) {
    m_gapDeg = std::move(gapDeg);
    if (m_mode == DisplayMode::CoverageGap) m_coloursDirty = true;
    invalidate();
}

void Viewport::snapToView(const model::Camera& viewCamera, const QImage& photo) {
    m_viewCamera = viewCamera;
    const qreal dpr = devicePixelRatioF();
    const int w = std::max(1, static_cast<int>(std::lround(width() * dpr)));
    const int h = std::max(1, static_cast<int>(std::lround(height() * dpr)));
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    if (m_mesh && m_mesh->vertexCount() > 0) target = model::bounds(*m_mesh).center().cast<double>();
    m_orbit.reset(fitCameraToWidget(viewCamera, w, h, &m_photoRect), target);
    m_photo = photo;
    m_snapped = true;
    invalidate();
}

void Viewport::setPhotoOpacity(double opacity) {
    m_photoOpacity = std::clamp(opacity, 0.0, 1.0);
    update();
}

void Viewport::setErrorMap(const QImage& map) {
    m_errorMap = map;
    update();
}

void Viewport::setInteracting(bool interacting) {
    if (m_interacting == interacting) return;
    m_interacting = interacting;
    invalidate();
}

void Viewport::invalidate() {
    m_frameDirty = true;
    update();
}

void Viewport::resizeGL(int, int) {
    // Qt gives the size in device-independent pixels; the camera is in the framebuffer's.
    const qreal dpr = devicePixelRatioF();
    const int width = std::max(1, static_cast<int>(std::lround(this->width() * dpr)));
    const int height = std::max(1, static_cast<int>(std::lround(this->height() * dpr)));
    if (m_snapped && m_viewCamera.width > 0) {
        Eigen::Vector3d target = m_orbit.target();
        m_orbit.reset(fitCameraToWidget(m_viewCamera, width, height, &m_photoRect), target);
    } else {
        m_orbit.resize(width, height);
    }
    m_frameDirty = true;
}

void Viewport::paintGL() {
    QElapsedTimer timer;
    timer.start();
    if (!m_glReady || !m_useGpu) {
        paintCpu();
    } else {
        glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
        glViewport(0, 0, camera().width, camera().height);
        glClearColor(kBackground[0], kBackground[1], kBackground[2], 1.0f);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        if (haveModel() && m_mode == DisplayMode::Relit) paintRelitGpu();
        else if (m_mesh && m_mode != DisplayMode::Relit && m_mode != DisplayMode::ControlError) paintVertexColours();
        else if (haveModel() && m_mode == DisplayMode::ControlError) paintRelitGpu();
        if (m_snapped && m_mode == DisplayMode::ControlError && !m_errorMap.isNull()) paintPhoto(m_errorMap, 1.0);
        else if (m_snapped && m_photoOpacity > 0 && !m_photo.isNull()) paintPhoto(m_photo, m_photoOpacity);
        glFinish();  // the time shown is the frame's, not the time to queue it (it is waited for anyway)
    }
    m_lastFrameMs = static_cast<double>(timer.nsecsElapsed()) / 1e6;
    emit frameDrawn(m_lastFrameMs);
}

void Viewport::paintRelitGpu() {
    const model::Camera& cam = camera();
    const model::Camera renderCamera = m_interacting ? cam.scaled(0.5) : cam;
    if (m_frameDirty || !m_frame || m_frame->width != renderCamera.width || m_frame->height != renderCamera.height) {
        render::RenderOptions options;
        options.ambient = m_settings.ambient;
        options.shadows = m_settings.shadows;
        options.shadowMapSize = m_interacting ? std::max(256, m_settings.shadowMapSize / 2) : m_settings.shadowMapSize;
        auto frame = m_renderer->renderOnGpu(*m_mesh, m_model->fit, renderCamera, lightWorld(), options);
        makeCurrent();  // the renderer made the widget's context current too; the FBO binding is ours
        if (!frame) {
            emit notice(1, "the GPU render failed (" + QString::fromStdString(frame.error().message) +
                               "): the CPU renderer draws the model from now on");
            m_useGpu = false;
            paintCpu();
            return;
        }
        m_frame = std::move(*frame);
        m_frameDirty = false;
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glBindFramebuffer(GL_FRAMEBUFFER, defaultFramebufferObject());
    glViewport(0, 0, cam.width, cam.height);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    m_relitProgram->bind();
    glUniform2i(m_relitProgram->uniformLocation("uSize"), cam.width, cam.height);
    glUniform2i(m_relitProgram->uniformLocation("uFrameSize"), m_frame->width, m_frame->height);
    m_relitProgram->setUniformValue("uBackground", kBackground[0], kBackground[1], kBackground[2]);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, m_frame->colour.id());
    glBindVertexArray(m_emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    m_relitProgram->release();
}

void Viewport::uploadColours() {
    const model::Mesh& mesh = *m_mesh;
    glBindVertexArray(m_meshVao);
    if (m_uploadedMesh != &mesh) {
        glBindBuffer(GL_ARRAY_BUFFER, m_positionVbo);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.positions.size() * sizeof(model::Vec3f)),
                     mesh.positions.data(), GL_STATIC_DRAW);
        glEnableVertexAttribArray(0);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(model::Vec3f), nullptr);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, m_indexVbo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.triangles.size() * sizeof(model::Triangle)),
                     mesh.triangles.data(), GL_STATIC_DRAW);
        m_uploadedMesh = &mesh;
    }
    const std::vector<Rgb> colours = vertexColours(m_mode, mesh, m_model ? &m_model->fit : nullptr, m_gapDeg);
    glBindBuffer(GL_ARRAY_BUFFER, m_colourVbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(colours.size() * sizeof(Rgb)), colours.data(), GL_DYNAMIC_DRAW);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Rgb), nullptr);
    glBindVertexArray(0);
    m_coloursDirty = false;
}

void Viewport::paintVertexColours() {
    if (m_coloursDirty || m_uploadedMesh != m_mesh.get()) uploadColours();
    const model::Camera& cam = camera();
    const Eigen::Vector3f extent = model::bounds(*m_mesh).max - model::bounds(*m_mesh).min;
    const float depth = static_cast<float>(cam.toCamera(m_orbit.target()).z());
    const float radius = extent.norm();
    const float nearZ = std::max(depth - 2 * radius, depth * 1e-3f + 1e-6f), farZ = depth + 2 * radius;
    glEnable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    m_colourProgram->bind();
    m_colourProgram->setUniformValue("uMvp", clipFromCamera(cam, nearZ, farZ));
    glBindVertexArray(m_meshVao);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(m_mesh->triangles.size() * 3), GL_UNSIGNED_INT, nullptr);
    glBindVertexArray(0);
    m_colourProgram->release();
    glDisable(GL_DEPTH_TEST);
}

void Viewport::paintPhoto(const QImage& image, double opacity) {
    glBindTexture(GL_TEXTURE_2D, m_photoTexture);
    if (m_uploadedImageKey != image.cacheKey()) {  // the photo and the error map share the texture
        const QImage rgba = image.convertToFormat(QImage::Format_RGBA8888);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, rgba.width(), rgba.height(), 0, GL_RGBA, GL_UNSIGNED_BYTE, rgba.constBits());
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        m_uploadedImageKey = image.cacheKey();
    }
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    m_photoProgram->bind();
    m_photoProgram->setUniformValue("uRect", static_cast<float>(m_photoRect[0]), static_cast<float>(m_photoRect[1]),
                                   static_cast<float>(m_photoRect[2]), static_cast<float>(m_photoRect[3]));
    glUniform2i(m_photoProgram->uniformLocation("uSize"), camera().width, camera().height);
    m_photoProgram->setUniformValue("uOpacity", static_cast<float>(opacity));
    m_photoProgram->setUniformValue("uPhoto", 0);
    glActiveTexture(GL_TEXTURE0);
    glBindVertexArray(m_emptyVao);
    glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
    glBindVertexArray(0);
    m_photoProgram->release();
    glDisable(GL_BLEND);
}

void Viewport::paintCpu() {
    QPainter painter(this);
    painter.fillRect(rect(), QColor::fromRgbF(kBackground[0], kBackground[1], kBackground[2]));
    if (!haveModel()) return;
    if (m_frameDirty || m_cpuFrame.isNull()) {
        render::RenderOptions options;
        options.ambient = m_settings.ambient;
        options.shadows = m_settings.shadows;
        options.shadowMapSize = m_settings.shadowMapSize;
        const auto r = render::renderRelit(*m_mesh, m_model->fit, camera(), lightWorld(), options);
        m_cpuFrame = toQImage(io::toSrgb8(r.rgba));
        m_frameDirty = false;
    }
    painter.drawImage(QRectF(0, 0, width(), height()), m_cpuFrame);
    if (m_snapped && m_photoOpacity > 0 && !m_photo.isNull()) {
        painter.setOpacity(m_photoOpacity);
        const qreal dpr = devicePixelRatioF();
        painter.drawImage(QRectF(m_photoRect[0] / dpr, m_photoRect[1] / dpr, m_photoRect[2] / dpr, m_photoRect[3] / dpr),
                          m_photo);
    }
}

void Viewport::mousePressEvent(QMouseEvent* e) {
    m_lastMouse = e->position().toPoint();
    setInteracting(true);
}

void Viewport::mouseReleaseEvent(QMouseEvent*) { setInteracting(false); }

void Viewport::mouseMoveEvent(QMouseEvent* e) {
    const QPoint p = e->position().toPoint();
    const qreal dpr = devicePixelRatioF();
    const double dx = (p.x() - m_lastMouse.x()) * dpr, dy = (p.y() - m_lastMouse.y()) * dpr;
    m_lastMouse = p;
    if (e->buttons() & Qt::RightButton || (e->buttons() & Qt::LeftButton && e->modifiers() & Qt::ShiftModifier))
        m_orbit.pan(dx, dy);
    else if (e->buttons() & Qt::LeftButton)
        m_orbit.orbit(dx, dy);
    else
        return;
    m_snapped = false;
    emit cameraMoved();
    invalidate();
}

void Viewport::wheelEvent(QWheelEvent* e) {  // one step at a time: full frames
    m_orbit.zoom(std::pow(0.999, e->angleDelta().y()));
    m_snapped = false;
    emit cameraMoved();
    invalidate();
}

}  // namespace relume::studio
