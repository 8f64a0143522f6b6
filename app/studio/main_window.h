#pragma once
// Relume Studio's main window: the viewport in the centre; docks for the photos, the light dial,
// calibration, validation, notices and history; a status bar with the running stage, its
// progress and Cancel. Every change goes to the Engine (engine.h) and is committed by it at once:
// there is nothing to save, and a crash loses at most the command that was running.
#include <QMainWindow>
#include <QImage>
#include <QStringList>
#include <filesystem>
#include <memory>

#include "engine.h"
#include "studio_options.h"
#include "viewport/display_modes.h"

class QComboBox;
class QLabel;
class QMenu;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QSlider;
class QTableWidget;

namespace relume::studio {

class CalibrationPanel;
class CaptureController;
class CapturePanel;
class ScreenBlanker;
class LightPanel;
class PhotosPanel;
class UndoAdapter;
class Viewport;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    Engine& engine() { return *m_engine; }
    Viewport* viewport() const { return m_viewport; }
    PhotosPanel* photos() const { return m_photos; }
    LightPanel* lightPanel() const { return m_light; }
    UndoAdapter* undo() const { return m_undo; }
    QComboBox* modeBox() const { return m_modeBox; }
    QTableWidget* validationTable() const { return m_validation; }
    QPlainTextEdit* notices() const { return m_notices; }
    QPushButton* cancelButton() const { return m_cancel; }
    CaptureController* capture() const { return m_capture; }
    CapturePanel* capturePanel() const { return m_capturePanel; }
    int currentView() const;

    // The actions behind the menus, callable without their dialogs (tests, the command line).
    void openProject(const QString& folder);
    // ... and then the command line's view, light, mode and photos to add (studio_options.h).
    void openProject(const QString& folder, const StudioOptions& start);
    void addPhotoFiles(const QStringList& files);
    void exportTo(const QString& path);
    void setMode(DisplayMode mode);

protected:
    void closeEvent(QCloseEvent* e) override;
    void dragEnterEvent(QDragEnterEvent* e) override;
    void dropEvent(QDropEvent* e) override;

private:
    void buildMenus();
    void buildDocks();
    void buildCaptureDock();  // main_window_capture.cpp
    void offerToReleaseCamera();
    void buildToolbar();
    void refreshProject();
    void refreshModel();
    void refreshViewChoice();
    void refreshCalibration();
    void snapToCurrentView();
    void onFinished(const QString& what, bool ok, const QString& message);
    int calibrationView() const;  // the view of the photo the calibration dock shows
    void requestSuggestion();     // the next light for the current view, when it is aligned
    void onSessionEvent(const pipeline::Event& e);
    void addNotice(int severity, const QString& text);
    void rememberRecent(const QString& folder);
    void rebuildRecentMenu();
    void newProjectDialog();
    void openDialog();
    void addPhotosDialog();
    void importRtiDialog();
    void importLightsDialog();
    void importCameraDialog();
    void suggestAmongCandidates();
    void offerToLocate(const QString& folder, const QStringList& files, bool meshMissing);
    void exportDialog(bool gltf);
    void setLightDialog(int photo);
    std::filesystem::path viewPhotoPath(int view) const;  // the view's first photo; empty: none

    Engine* m_engine;
    UndoAdapter* m_undo;
    Viewport* m_viewport;
    PhotosPanel* m_photos;
    LightPanel* m_light;
    CalibrationPanel* m_calibration;
    CaptureController* m_capture;
    CapturePanel* m_capturePanel;
    ScreenBlanker* m_blanker;
    QTableWidget* m_validation;
    QLabel* m_errorMap;
    QPlainTextEdit* m_notices;
    QComboBox *m_viewBox, *m_modeBox;
    QSlider* m_opacity;
    QLabel *m_stage, *m_frameLabel;
    QProgressBar* m_progress;
    QPushButton* m_cancel;
    QMenu* m_recentMenu = nullptr;
    QList<QAction*> m_needProject;   // enabled once a project is open
    QList<QAction*> m_needWritable;  // ... and only when it may be changed
    int m_calibrationPhoto = -1, m_calibrationView = -1;
    QImage m_calibrationImage;
    bool m_suggestPending = false;
    bool m_missingOffered = false;  // the mesh was missing: the open's failure needs no second window
};

}  // namespace relume::studio
