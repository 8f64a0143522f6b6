#pragma once
// The new-project wizard: the project folder and the mesh; the first view from a camera file or
// from a photo (its pose aligned later); optionally a colour chart photo. It only gathers the
// answers (request()); the engine makes the project.
#include <QWizard>

#include "engine.h"

class QDoubleSpinBox;
class QLineEdit;
class QRadioButton;

namespace relume::studio {

class NewProjectWizard : public QWizard {
    Q_OBJECT
public:
    explicit NewProjectWizard(QWidget* parent = nullptr);
    NewProjectRequest request() const;
    // The fields, for tests that fill them in.
    QLineEdit *folder, *mesh, *camera, *photo, *viewName, *chart;
    QRadioButton *fromCamera, *fromPhoto;
    QDoubleSpinBox* focal;  // with a photo: the focal in pixels when its EXIF has none (0: from EXIF)
};

}  // namespace relume::studio
