#pragma once
// The viewport: the fitted model relit from the viewport's camera, on the widget's own GL 4.3
// core context with the GPU renderer's compute shaders (render/gpu_relight_renderer.h: the same
// GLSL and shadow map as `relume render`), its colour buffer drawn as sRGB without a read back;
// the other display modes as per-vertex colours on the mesh; the view's photo over it with an
// opacity, to judge the alignment. Without a 4.3 context, the CPU renderer's image is drawn
// (QPainter), with a notice. Mouse: left drag turns about the object, right (or shift) drag
// moves, the wheel zooms; every gesture leaves the view's camera (snapToView comes back).
#include <Eigen/Core>
#include <QImage>
#include <QOpenGLFunctions_4_3_Core>
#include <QOpenGLShaderProgram>
#include <QOpenGLWidget>
#include <memory>
#include <optional>

#include "model/mesh.h"
#include "pipeline/snapshots.h"
#include "render/gpu_relight_renderer.h"
#include "viewport/display_modes.h"
#include "viewport/orbit_camera.h"

namespace relume::studio {

class WidgetGlContext;

struct ViewportSettings {
    double ambient = 0.0;
    int shadowMapSize = 2048;
    bool shadows = true;
};

class Viewport : public QOpenGLWidget, protected QOpenGLFunctions_4_3_Core {
    Q_OBJECT
public:
    explicit Viewport(QWidget* parent = nullptr);
    ~Viewport() override;

    void setMesh(std::shared_ptr<const model::Mesh> mesh);
    void setModel(std::shared_ptr<const pipeline::ModelSnapshot> model);
    void setSettings(const ViewportSettings& settings);
    // The render light, unit, in the frame of `viewCamera` (lp convention: x right, y up, z to the
    // camera), as `relume render --light` takes it; it stays put in the world while orbiting.
    void setLight(const Eigen::Vector3d& lightLp, const model::Camera& viewCamera);
    void setMode(DisplayMode mode);
    DisplayMode mode() const { return m_mode; }
    void setGaps(std::vector<float> gapDeg);
    // Back to the view's camera, with its photo (may be null) for the overlay.
    void snapToView(const model::Camera& viewCamera, const QImage& photo);
    void setPhotoOpacity(double opacity);
    // The control-photo error map shown in the error mode (null: none measured yet).
    void setErrorMap(const QImage& map);
    // While the user drags (the light, the camera), relit frames are drawn at half the resolution
    // with a half-size shadow map, to keep up with the mouse; the full frame follows on release.
    void setInteracting(bool interacting);
    // Forces the CPU renderer (the fallback), as without a 4.3 context.
    void setCpuOnly(bool cpu);

    const model::Camera& camera() const { return m_orbit.camera(); }
    bool snapped() const { return m_snapped; }
    // "gpu" or "cpu": who drew the last relit frame.
    QString renderer() const { return m_useGpu ? "gpu" : "cpu"; }
    double lastFrameMs() const { return m_lastFrameMs; }
    // Re-renders now, for the next grab (a screenshot, a test).
    void invalidate();

signals:
    void notice(int severity, const QString& text);
    void frameDrawn(double milliseconds);
    void cameraMoved();

protected:
    void initializeGL() override;
    void paintGL() override;
    void resizeGL(int width, int height) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;
    void wheelEvent(QWheelEvent* e) override;

private:
    void paintRelitGpu();
    void paintVertexColours();
    void paintPhoto(const QImage& image, double opacity);
    void paintCpu();
    void uploadColours();
    void releaseGl();
    bool haveModel() const { return m_model && m_mesh && m_model->fit.vertexCount() == m_mesh->vertexCount(); }
    Eigen::Vector3d lightWorld() const;

    std::shared_ptr<const model::Mesh> m_mesh;
    std::shared_ptr<const pipeline::ModelSnapshot> m_model;
    ViewportSettings m_settings;
    Eigen::Vector3d m_lightLp = Eigen::Vector3d::UnitZ();
    model::Camera m_lightFrame;  // the view whose frame the light is given in
    DisplayMode m_mode = DisplayMode::Relit;
    std::vector<float> m_gapDeg;
    OrbitCamera m_orbit;
    model::Camera m_viewCamera;
    Eigen::Vector4d m_photoRect = Eigen::Vector4d::Zero();
    bool m_snapped = false;
    QImage m_photo, m_errorMap;
    double m_photoOpacity = 0.0;
    QPoint m_lastMouse;

    bool m_glReady = false, m_useGpu = false, m_cpuOnly = false;
    std::unique_ptr<WidgetGlContext> m_gpuContext;
    std::optional<render::GpuRelightRenderer> m_renderer;
    std::optional<render::GpuFrame> m_frame;
    bool m_frameDirty = true, m_coloursDirty = true, m_interacting = false;
    // Made in initializeGL, gone in releaseGl (a widget can be given a new context: a new window).
    std::unique_ptr<QOpenGLShaderProgram> m_relitProgram, m_colourProgram, m_photoProgram;
    bool m_shadersOk = false;
    GLuint m_emptyVao = 0, m_meshVao = 0, m_positionVbo = 0, m_colourVbo = 0, m_indexVbo = 0, m_photoTexture = 0;
    const model::Mesh* m_uploadedMesh = nullptr;
    qint64 m_uploadedImageKey = 0;  // QImage::cacheKey of the image in m_photoTexture
    QImage m_cpuFrame;  // the CPU renderer's last frame (fallback)
    double m_lastFrameMs = 0;
};

}  // namespace relume::studio
