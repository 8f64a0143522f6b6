#pragma once
// Black windows over every screen while an exposure runs, so that no monitor light reaches the
// object (RTI is shot in the dark). They go at the shot's first file, or after a timeout should the
// camera never answer.
#include <QList>
#include <QObject>
#include <QPointer>
#include <QTimer>
#include <QWidget>

namespace relume::studio {

class ScreenBlanker : public QObject {
    Q_OBJECT
public:
    explicit ScreenBlanker(QObject* parent = nullptr);
    ~ScreenBlanker() override;
    void blank();
    void unblank();
    bool blanked() const { return !m_windows.isEmpty(); }

private:
    QList<QPointer<QWidget>> m_windows;
    QTimer m_timeout;
};

}  // namespace relume::studio
