#include "new_project_wizard.h"

#include <QDir>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QWizardPage>

namespace relume::studio {
namespace {

// A line edit with a "Browse…" button beside it.
QWidget* withBrowse(QWidget* parent, QLineEdit* edit, bool directory, const QString& filter) {
    auto* row = new QWidget(parent);
    auto* layout = new QHBoxLayout(row);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addWidget(edit, 1);
    auto* browse = new QPushButton("Browse…", row);
    layout->addWidget(browse);
    QObject::connect(browse, &QPushButton::clicked, row, [row, edit, directory, filter] {
        const QString chosen = directory ? QFileDialog::getSaveFileName(row, "New project folder")
                                         : QFileDialog::getOpenFileName(row, "Choose a file", {}, filter);
        if (!chosen.isEmpty()) edit->setText(chosen);
    });
    return row;
}

class CheckedPage : public QWizardPage {
public:
    std::function<QString()> check;  // empty: fine; else what is wrong
    QLabel* problem = nullptr;
    bool validatePage() override {
        const QString why = check ? check() : QString();
        if (problem) problem->setText(why);
        return why.isEmpty();
    }
};

}  // namespace

NewProjectWizard::NewProjectWizard(QWidget* parent) : QWizard(parent) {
    setWindowTitle("New Relume project");
    setObjectName("newProjectWizard");
    folder = new QLineEdit(this);
    folder->setObjectName("folder");
    mesh = new QLineEdit(this);
    mesh->setObjectName("mesh");
    camera = new QLineEdit(this);
    camera->setObjectName("camera");
    photo = new QLineEdit(this);
    photo->setObjectName("photo");
    viewName = new QLineEdit("front", this);
    viewName->setObjectName("viewName");
    chart = new QLineEdit(this);
    chart->setObjectName("chart");
    fromCamera = new QRadioButton("A camera file (calibrated, e.g. from photogrammetry)", this);
    fromPhoto = new QRadioButton("A photo of the view (the pose is aligned afterwards)", this);
    fromCamera->setChecked(true);
    focal = new QDoubleSpinBox(this);
    focal->setObjectName("focal");
    focal->setRange(0, 1e6);
    focal->setDecimals(1);
    focal->setSpecialValueText("from the photo's EXIF");
    focal->setSuffix(" px");

    auto* first = new CheckedPage;
    first->setTitle("The project and the object's mesh");
    first->setSubTitle("The project folder must not exist yet (or be empty); the mesh is copied into it.");
    auto* f1 = new QFormLayout(first);
    f1->addRow("Project folder", withBrowse(first, folder, true, {}));
    f1->addRow("Mesh (PLY, OBJ, STL, OFF)", withBrowse(first, mesh, false, "Meshes (*.ply *.obj *.stl *.off)"));
    first->problem = new QLabel(first);
    first->problem->setStyleSheet("color: #d33");
    f1->addRow(first->problem);
    first->check = [this]() -> QString {
        if (folder->text().isEmpty()) return "Choose the project folder.";
        const QDir dir(folder->text());
        if (dir.exists() && !dir.isEmpty()) return folder->text() + " exists and is not empty: choose a new folder.";
        if (!QFileInfo(mesh->text()).isFile()) return "Choose the mesh file (" + mesh->text() + " is not a file).";
        return {};
    };
    addPage(first);

    auto* second = new CheckedPage;
    second->setTitle("The first view");
    second->setSubTitle("Where the camera stands for the photos of this view.");
    auto* f2 = new QFormLayout(second);
    f2->addRow("Name", viewName);
    f2->addRow(fromCamera);
    f2->addRow("Camera JSON", withBrowse(second, camera, false, "Camera (*.json)"));
    f2->addRow(fromPhoto);
    f2->addRow("Photo", withBrowse(second, photo, false, "Photos (*.jpg *.jpeg *.png *.tif *.tiff *.nef *.cr2 *.arw *.dng)"));
    f2->addRow("Focal", focal);
    second->problem = new QLabel(second);
    second->problem->setStyleSheet("color: #d33");
    f2->addRow(second->problem);
    second->check = [this]() -> QString {
        const QLineEdit* given = fromCamera->isChecked() ? camera : photo;
        if (!QFileInfo(given->text()).isFile()) return "Choose the " + QString(fromCamera->isChecked() ? "camera file" : "photo") + ".";
        return {};
    };
    addPage(second);

    auto* third = new CheckedPage;
    third->setTitle("Colour chart (optional)");
    third->setSubTitle("A photo of a ColorChecker in the view's light calibrates the colours; leave empty to skip.");
    auto* f3 = new QFormLayout(third);
    f3->addRow("Chart photo", withBrowse(third, chart, false, "Photos (*.jpg *.jpeg *.png *.tif *.tiff)"));
    addPage(third);
}

NewProjectRequest NewProjectWizard::request() const {
    NewProjectRequest r;
    r.folder = folder->text();
    r.mesh = mesh->text();
    if (fromCamera->isChecked()) r.view.camera = camera->text().toStdString();
    else r.view.photo = photo->text().toStdString();
    if (!fromCamera->isChecked() && focal->value() > 0) r.view.focalPx = focal->value();
    r.view.name = viewName->text().toStdString();
    r.chartPhoto = chart->text();
    return r;
}

}  // namespace relume::studio
