#pragma once
// The light dial: the hemisphere of light directions in the current view's frame (lp convention:
// x right, y up, z towards the camera), seen from the camera, the rim at elevation 0. It shows the
// photos' lights coloured by their state, the suggested next lights numbered with their expected
// gain, candidate positions (an .lp's) and the render light, which the user drags to relight.
#include <Eigen/Core>
#include <QVector>
#include <QWidget>
#include <optional>

#include "engine.h"

class QDoubleSpinBox;
#include "panels/photo_status.h"

namespace relume::studio {

class LightDial : public QWidget {
    Q_OBJECT
public:
    struct MeasuredLight {
        Eigen::Vector3d lightLp;
        PhotoState state = PhotoState::LightFound;
        int photo = 0;
    };
    explicit LightDial(QWidget* parent = nullptr);
    void setMeasured(QVector<MeasuredLight> lights);
    void setSuggested(QVector<SuggestedLight> lights);
    void setCandidates(QVector<Eigen::Vector3d> lightsLp);
    void setRenderLight(const Eigen::Vector3d& lightLp);  // does not emit renderLightChanged
    const Eigen::Vector3d& renderLight() const { return m_render; }
    // The widget point of a direction (the upper hemisphere; lower ones on the rim), and back.
    QPointF toWidget(const Eigen::Vector3d& lightLp) const;
    Eigen::Vector3d fromWidget(const QPointF& p) const;
    QSize sizeHint() const override { return {240, 240}; }

signals:
    void renderLightChanged(const Eigen::Vector3d& lightLp);
    void dragging(bool active);  // the render light is being dragged (the viewport draws lighter frames)

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;

private:
    double radius() const;
    QPointF centre() const;
    QVector<MeasuredLight> m_measured;
    QVector<SuggestedLight> m_suggested;
    QVector<Eigen::Vector3d> m_candidates;
    Eigen::Vector3d m_render = Eigen::Vector3d(0, 0, 1);
};

// The dial with the render light's azimuth and elevation as spin boxes (exact positions).
class LightPanel : public QWidget {
    Q_OBJECT
public:
    explicit LightPanel(QWidget* parent = nullptr);
    LightDial* dial() const { return m_dial; }
    void setRenderLight(const Eigen::Vector3d& lightLp);

signals:
    void renderLightChanged(const Eigen::Vector3d& lightLp);

private:
    void fromSpinBoxes();
    LightDial* m_dial;
    QDoubleSpinBox *m_azimuth, *m_elevation;
    bool m_updating = false;
};

// Azimuth and elevation (degrees, model::azimuthElevation's convention) to an lp direction.
Eigen::Vector3d lightFromAzimuthElevation(double azimuthDeg, double elevationDeg);

}  // namespace relume::studio
