#pragma once
// The calibration dock: a photo of the current view with its chrome spheres' outlines and each
// sphere's highlight; dragging inside an outline moves it, dragging its rim resizes it, and the
// edited outlines are handed on (spheresEdited) for the engine to store. Buttons find the spheres,
// and align the view (the mutual-information refinement, with progress; Undo reverts it).
#include <Eigen/Core>
#include <QImage>
#include <QWidget>
#include <optional>
#include <vector>

#include "model/project.h"

class QLabel;

namespace relume::studio {

class SphereEditor : public QWidget {
    Q_OBJECT
public:
    explicit SphereEditor(QWidget* parent = nullptr);
    // `photo` may be a reduced copy: `fullSize` is the photo's own size, in whose pixels the
    // outlines and highlights are (the view camera's width and height).
    void setPhoto(const QImage& photo, QSize fullSize, std::vector<model::SphereOutline> spheres,
                  std::vector<std::optional<Eigen::Vector2d>> highlights);
    void clear();
    const std::vector<model::SphereOutline>& spheres() const { return m_spheres; }
    QSize sizeHint() const override { return {320, 240}; }

signals:
    void spheresEdited(const std::vector<model::SphereOutline>& spheres);

protected:
    void paintEvent(QPaintEvent*) override;
    void mousePressEvent(QMouseEvent* e) override;
    void mouseMoveEvent(QMouseEvent* e) override;
    void mouseReleaseEvent(QMouseEvent* e) override;

private:
    double scale() const;  // widget pixels per photo pixel (of the full-size photo)
    QPointF toWidget(const Eigen::Vector2d& p) const;
    Eigen::Vector2d toPhoto(const QPointF& p) const;
    QImage m_photo;
    QSize m_fullSize;
    std::vector<model::SphereOutline> m_spheres;
    std::vector<std::optional<Eigen::Vector2d>> m_highlights;
    int m_dragged = -1;
    bool m_resizing = false, m_moved = false;
    Eigen::Vector2d m_grab = Eigen::Vector2d::Zero();
};

class CalibrationPanel : public QWidget {
    Q_OBJECT
public:
    explicit CalibrationPanel(QWidget* parent = nullptr);
    SphereEditor* editor() const { return m_editor; }
    void setColourReport(double deltaEBefore, double deltaEAfter);
    void setPhotoName(const QString& name);

signals:
    void findSpheresRequested();
    void alignRequested();

private:
    SphereEditor* m_editor;
    QLabel *m_photoName, *m_colour;
};

}  // namespace relume::studio
