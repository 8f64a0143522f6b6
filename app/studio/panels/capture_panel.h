#pragma once
// The Capture dock: connect to the tethered camera, its settings, live view with clipping and an
// RGB histogram, the shoot button (and the space bar), the last shot with its clipping, and the
// option to blank the screen during an exposure (the monitor's light would reach the object).
// It talks to the CaptureController only; what the shots do to the project the other docks show.
#include <QMap>
#include <QWidget>

class QCheckBox;
class QComboBox;
class QFormLayout;
class QLabel;
class QPushButton;

namespace relume::studio {

class CaptureController;
class HistogramView;

class CapturePanel : public QWidget {
    Q_OBJECT
public:
    CapturePanel(CaptureController& controller, QWidget* parent = nullptr);

    // The open project's views (names) and whether shots may be added.
    void setProject(const QStringList& views, int currentView, bool writable);
    // The newest processed shot: its photo on disk, and what became of it.
    void showShot(const QString& photoFile, const QString& file, const QString& summary, bool ok);
    bool blankDuringExposure() const;

    QPushButton* connectButton() const { return m_connect; }
    QPushButton* shootButton() const { return m_shoot; }
    QCheckBox* liveViewBox() const { return m_liveView; }
    QLabel* statusLabel() const { return m_status; }
    QLabel* previewLabel() const { return m_preview; }
    QLabel* lastShotLabel() const { return m_lastShot; }
    QLabel* lastShotText() const { return m_lastText; }
    HistogramView* histogram() const { return m_histogram; }
    QComboBox* settingBox(const QString& key) const { return m_settings.value(key, nullptr); }
    int previewFrames() const { return m_frames; }

signals:
    // The dock asks the main window to connect (the window knows the project's folder) or to
    // offer releasing a camera another program holds.
    void connectRequested(int view);
    void releaseRequested();

private:
    void setConnected(bool connected, const QString& camera, const QString& note);
    void showFrame(const QImage& frame, QLabel* target, bool histogram);

    CaptureController& m_controller;
    QComboBox* m_view;
    QPushButton *m_connect, *m_shoot;
    QLabel *m_status, *m_state, *m_preview, *m_lastShot, *m_lastText;
    QCheckBox *m_liveView, *m_blank;
    QFormLayout* m_form;
    QMap<QString, QComboBox*> m_settings;
    HistogramView* m_histogram;
    bool m_writable = false, m_connected = false;
    int m_frames = 0;
};

}  // namespace relume::studio
