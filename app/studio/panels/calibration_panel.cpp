#include "panels/calibration_panel.h"

#include <QHBoxLayout>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QVBoxLayout>
#include <cmath>

namespace relume::studio {

SphereEditor::SphereEditor(QWidget* parent) : QWidget(parent) {
    setMinimumSize(200, 150);
    setToolTip("Drag inside a sphere's outline to move it, on its rim to resize it");
}

void SphereEditor::setPhoto(const QImage& photo, QSize fullSize, std::vector<model::SphereOutline> spheres,
                            std::vector<std::optional<Eigen::Vector2d>> highlights) {
    if (m_dragged >= 0) return;  // the user's drag wins over a refresh; its edit comes back with the next one
    m_photo = photo;
    m_fullSize = fullSize.isValid() ? fullSize : photo.size();
    m_spheres = std::move(spheres);
    m_highlights = std::move(highlights);
    update();
}

void SphereEditor::clear() {
    m_photo = {};
    m_spheres.clear();
    m_highlights.clear();
    m_dragged = -1;
    update();
}

double SphereEditor::scale() const {
    if (m_photo.isNull() || m_fullSize.isEmpty()) return 1;
    return std::min(width() / static_cast<double>(m_fullSize.width()), height() / static_cast<double>(m_fullSize.height()));
}

QPointF SphereEditor::toWidget(const Eigen::Vector2d& p) const {
    const double s = scale();
    const double ox = (width() - m_fullSize.width() * s) / 2, oy = (height() - m_fullSize.height() * s) / 2;
    return {ox + (p.x() + 0.5) * s, oy + (p.y() + 0.5) * s};
}

Eigen::Vector2d SphereEditor::toPhoto(const QPointF& p) const {
    const double s = scale();
    const double ox = (width() - m_fullSize.width() * s) / 2, oy = (height() - m_fullSize.height() * s) / 2;
    return {(p.x() - ox) / s - 0.5, (p.y() - oy) / s - 0.5};
}

void SphereEditor::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), palette().window());
    if (m_photo.isNull()) {
        p.drawText(rect(), Qt::AlignCenter | Qt::TextWordWrap, "Select a photo of the view to see its spheres");
        return;
    }
    p.setRenderHint(QPainter::Antialiasing);
    const QPointF topLeft = toWidget({-0.5, -0.5});
    p.drawImage(QRectF(topLeft, QSizeF(m_fullSize.width() * scale(), m_fullSize.height() * scale())), m_photo);
    for (std::size_t i = 0; i < m_spheres.size(); ++i) {
        const auto& s = m_spheres[i];
        p.setPen(QPen(QColor(0, 220, 255), 2));
        p.setBrush(Qt::NoBrush);
        const QPointF c = toWidget(s.center);
        p.save();
        p.translate(c);
        if (s.isEllipse) {
            p.rotate(s.angle * 180 / 3.14159265358979323846);
            p.drawEllipse(QPointF(0, 0), s.a * scale(), s.b * scale());
        } else {
            p.drawEllipse(QPointF(0, 0), s.radius * scale(), s.radius * scale());
        }
        p.restore();
        if (i < m_highlights.size() && m_highlights[i]) {
            p.setPen(QPen(QColor(255, 60, 60), 2));
            const QPointF h = toWidget(*m_highlights[i]);
            p.drawLine(h - QPointF(6, 0), h + QPointF(6, 0));
            p.drawLine(h - QPointF(0, 6), h + QPointF(0, 6));
        }
    }
}

void SphereEditor::mousePressEvent(QMouseEvent* e) {
    const Eigen::Vector2d at = toPhoto(e->position());
    m_dragged = -1;
    m_moved = false;
    for (std::size_t i = 0; i < m_spheres.size(); ++i) {
        const double d = (at - m_spheres[i].center).norm();
        const double rimBand = 6 / scale();
        if (std::abs(d - m_spheres[i].radius) < rimBand || d < m_spheres[i].radius) {
            m_dragged = static_cast<int>(i);
            m_resizing = std::abs(d - m_spheres[i].radius) < rimBand;
            m_grab = at - m_spheres[i].center;
            return;
        }
    }
}

void SphereEditor::mouseMoveEvent(QMouseEvent* e) {
    if (m_dragged < 0) return;
    auto& s = m_spheres[static_cast<std::size_t>(m_dragged)];
    const Eigen::Vector2d at = toPhoto(e->position());
    m_moved = true;
    if (m_resizing) {
        s.radius = std::max(2.0, (at - s.center).norm());
        s.a = s.b = s.radius;
        s.isEllipse = false;
    } else {
        s.center = at - m_grab;
    }
    update();
}

void SphereEditor::mouseReleaseEvent(QMouseEvent*) {
    if (m_dragged < 0) return;
    const auto edited = static_cast<std::size_t>(m_dragged);
    m_dragged = -1;
    if (!m_moved) return;  // a click is not an edit
    // The outline is the user's now: its rim fit figures no longer apply.
    m_spheres[edited].rimResidual = 0;
    m_spheres[edited].rimPoints = 0;
    emit spheresEdited(m_spheres);
}

CalibrationPanel::CalibrationPanel(QWidget* parent) : QWidget(parent), m_editor(new SphereEditor(this)) {
    m_photoName = new QLabel("No photo selected", this);
    m_colour = new QLabel("Colour chart: none (File ▸ New project takes one)", this);
    m_colour->setWordWrap(true);
    auto* find = new QPushButton("Find spheres", this);
    find->setObjectName("findSpheres");
    auto* align = new QPushButton("Align view (MI)", this);
    align->setObjectName("alignView");
    align->setToolTip("Refines the view's camera against the mesh by mutual information; Undo reverts it");
    connect(find, &QPushButton::clicked, this, &CalibrationPanel::findSpheresRequested);
    connect(align, &QPushButton::clicked, this, &CalibrationPanel::alignRequested);
    auto* buttons = new QHBoxLayout;
    buttons->addWidget(find);
    buttons->addWidget(align);
    auto* layout = new QVBoxLayout(this);
    layout->addWidget(m_photoName);
    layout->addWidget(m_editor, 1);
    layout->addLayout(buttons);
    layout->addWidget(m_colour);
}

void CalibrationPanel::setColourReport(double before, double after) {
    m_colour->setText(QString("Colour chart: mean ΔE00 %1 before, %2 after the correction").arg(before, 0, 'f', 2).arg(after, 0, 'f', 2));
}

void CalibrationPanel::setPhotoName(const QString& name) { m_photoName->setText(name); }

}  // namespace relume::studio
