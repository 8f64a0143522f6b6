#include "screen_blanker.h"

#include <QGuiApplication>
#include <QScreen>

namespace relume::studio {

ScreenBlanker::ScreenBlanker(QObject* parent) : QObject(parent) {
    m_timeout.setSingleShot(true);
    m_timeout.setInterval(60000);  // the longest exposure a lamp-lit RTI shot takes, and more
    connect(&m_timeout, &QTimer::timeout, this, &ScreenBlanker::unblank);
}

ScreenBlanker::~ScreenBlanker() { unblank(); }

void ScreenBlanker::blank() {
    if (blanked()) return;
    for (QScreen* screen : QGuiApplication::screens()) {
        auto* w = new QWidget(nullptr, Qt::FramelessWindowHint | Qt::WindowStaysOnTopHint | Qt::Tool);
        w->setObjectName("screenBlank");
        w->setAttribute(Qt::WA_DeleteOnClose);
        w->setAttribute(Qt::WA_ShowWithoutActivating);  // the main window keeps the keyboard
        w->setStyleSheet("background: black;");
        w->setCursor(Qt::BlankCursor);
        w->setGeometry(screen->geometry());
        w->show();
        m_windows.append(w);
    }
    m_timeout.start();
}

void ScreenBlanker::unblank() {
    m_timeout.stop();
    for (auto& w : m_windows)
        if (w) w->close();
    m_windows.clear();
}

}  // namespace relume::studio
