#include "panels/light_dial.h"

#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QMouseEvent>
#include <QPainter>
#include <QVBoxLayout>
#include <cmath>
#include <numbers>

#include "model/light.h"

namespace relume::studio {

Eigen::Vector3d lightFromAzimuthElevation(double azimuthDeg, double elevationDeg) {
    const double a = azimuthDeg * std::numbers::pi / 180, e = elevationDeg * std::numbers::pi / 180;
    return {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
}

LightDial::LightDial(QWidget* parent) : QWidget(parent) {
    setMinimumSize(160, 160);
    setToolTip("Drag to move the render light; dots are the photos' lights, numbers the next lamp positions");
}

double LightDial::radius() const { return std::max(10.0, std::min(width(), height()) / 2.0 - 14); }
QPointF LightDial::centre() const { return {width() / 2.0, height() / 2.0}; }

QPointF LightDial::toWidget(const Eigen::Vector3d& lightLp) const {
    Eigen::Vector2d xy(lightLp.x(), lightLp.y());
    if (lightLp.z() < 0 && xy.norm() > 0) xy.normalize();  // below the horizon: on the rim
    return centre() + QPointF(xy.x() * radius(), -xy.y() * radius());
}

Eigen::Vector3d LightDial::fromWidget(const QPointF& p) const {
    const QPointF d = (p - centre()) / radius();
    Eigen::Vector2d xy(d.x(), -d.y());
    // Just above the rim at most: a light at elevation 0 lights nothing on a flat object.
    const double maxR = std::cos(1.0 * std::numbers::pi / 180);
    if (xy.norm() > maxR) xy *= maxR / xy.norm();
    return {xy.x(), xy.y(), std::sqrt(std::max(0.0, 1 - xy.squaredNorm()))};
}

void LightDial::setMeasured(QVector<MeasuredLight> lights) {
    m_measured = std::move(lights);
    update();
}

void LightDial::setSuggested(QVector<SuggestedLight> lights) {
    m_suggested = std::move(lights);
    update();
}

void LightDial::setCandidates(QVector<Eigen::Vector3d> lightsLp) {
    m_candidates = std::move(lightsLp);
    update();
}

void LightDial::setRenderLight(const Eigen::Vector3d& lightLp) {
    m_render = lightLp.normalized();
    update();
}

void LightDial::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.setRenderHint(QPainter::Antialiasing);
    const QPointF c = centre();
    const double r = radius();
    p.setPen(QPen(palette().mid().color(), 1));
    p.setBrush(palette().base());
    p.drawEllipse(c, r, r);
    p.setBrush(Qt::NoBrush);
    for (double elevation : {30.0, 60.0}) {  // rings of constant elevation
        const double rr = r * std::cos(elevation * std::numbers::pi / 180);
        p.drawEllipse(c, rr, rr);
    }
    p.drawLine(QPointF(c.x() - r, c.y()), QPointF(c.x() + r, c.y()));
    p.drawLine(QPointF(c.x(), c.y() - r), QPointF(c.x(), c.y() + r));
    p.setPen(QPen(palette().mid().color(), 1, Qt::DotLine));
    for (const auto& l : m_candidates) p.drawEllipse(toWidget(l), 4, 4);
    for (const auto& m : m_measured) {
        p.setPen(Qt::NoPen);
        p.setBrush(photoStateColour(m.state));
        p.drawEllipse(toWidget(m.lightLp), 4.5, 4.5);
    }
    QFont small = font();
    small.setPointSizeF(std::max(7.0, small.pointSizeF() * 0.85));
    p.setFont(small);
    for (int i = 0; i < m_suggested.size(); ++i) {
        const QPointF at = toWidget(m_suggested[i].lightLp);
        p.setPen(QPen(QColor(255, 255, 255), 2));
        p.setBrush(QColor(40, 110, 220));
        p.drawEllipse(at, 8, 8);
        p.drawText(QRectF(at.x() - 8, at.y() - 8, 16, 16), Qt::AlignCenter, QString::number(i + 1));
        p.setPen(palette().text().color());
        p.drawText(at + QPointF(10, 4), QString("+%1°").arg(m_suggested[i].gain, 0, 'f', 1));
    }
    p.setPen(QPen(QColor(40, 40, 40), 1.5));
    p.setBrush(QColor(255, 220, 60));
    p.drawEllipse(toWidget(m_render), 7, 7);
}

void LightDial::mousePressEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton) emit dragging(true);
    mouseMoveEvent(e);
}

void LightDial::mouseReleaseEvent(QMouseEvent* e) {
    if (e->button() == Qt::LeftButton) emit dragging(false);
}

void LightDial::mouseMoveEvent(QMouseEvent* e) {
    if (!(e->buttons() & Qt::LeftButton)) return;
    m_render = fromWidget(e->position());
    update();
    emit renderLightChanged(m_render);
}

LightPanel::LightPanel(QWidget* parent) : QWidget(parent), m_dial(new LightDial(this)) {
    m_azimuth = new QDoubleSpinBox(this);
    m_azimuth->setRange(0, 360);  // model::azimuthElevation's range
    m_azimuth->setWrapping(true);
    m_azimuth->setSuffix("°");
    m_azimuth->setObjectName("azimuth");
    m_elevation = new QDoubleSpinBox(this);
    m_elevation->setRange(1, 90);
    m_elevation->setSuffix("°");
    m_elevation->setObjectName("elevation");
    auto* form = new QFormLayout;
    form->addRow("Azimuth", m_azimuth);
    form->addRow("Elevation", m_elevation);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(m_dial, 1);
    layout->addLayout(form);
    connect(m_dial, &LightDial::renderLightChanged, this, [this](const Eigen::Vector3d& l) {
        setRenderLight(l);
        emit renderLightChanged(l);
    });
    for (auto* box : {m_azimuth, m_elevation})
        connect(box, &QDoubleSpinBox::valueChanged, this, &LightPanel::fromSpinBoxes);
    setRenderLight(lightFromAzimuthElevation(0, 90));
}

void LightPanel::setRenderLight(const Eigen::Vector3d& lightLp) {
    m_updating = true;
    m_dial->setRenderLight(lightLp);
    const auto ae = model::azimuthElevation(lightLp.normalized());
    m_azimuth->setValue(ae.azimuthDeg);
    m_elevation->setValue(ae.elevationDeg);
    m_updating = false;
}

void LightPanel::fromSpinBoxes() {
    if (m_updating) return;
    const Eigen::Vector3d l = lightFromAzimuthElevation(m_azimuth->value(), m_elevation->value());
    m_dial->setRenderLight(l);
    emit renderLightChanged(l);
}

}  // namespace relume::studio
