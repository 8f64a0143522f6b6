#include "panels/clipping.h"

#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace relume::studio {

QImage withClipping(const QImage& frame, double* clipped) {
    QImage out = frame.convertToFormat(QImage::Format_RGB32);
    std::size_t count = 0;
    for (int y = 0; y < out.height(); ++y) {
        auto* row = reinterpret_cast<QRgb*>(out.scanLine(y));
        for (int x = 0; x < out.width(); ++x) {
            const QRgb p = row[x];
            if (qRed(p) >= kClipLevel || qGreen(p) >= kClipLevel || qBlue(p) >= kClipLevel) {
                row[x] = qRgb(255, 0, 0);
                ++count;
            }
        }
    }
    if (clipped) *clipped = out.isNull() ? 0.0 : static_cast<double>(count) / (out.width() * out.height());
    return out;
}

Histogram rgbHistogram(const QImage& frame) {
    Histogram h;
    for (auto& c : h) c.assign(256, 0);
    const QImage rgb = frame.convertToFormat(QImage::Format_RGB32);
    for (int y = 0; y < rgb.height(); ++y) {
        const auto* row = reinterpret_cast<const QRgb*>(rgb.constScanLine(y));
        for (int x = 0; x < rgb.width(); ++x) {
            ++h[0][qRed(row[x])];
            ++h[1][qGreen(row[x])];
            ++h[2][qBlue(row[x])];
        }
    }
    return h;
}

HistogramView::HistogramView(QWidget* parent) : QWidget(parent) {
    setMinimumHeight(60);
    for (auto& c : m_histogram) c.assign(256, 0);
}

void HistogramView::setHistogram(const Histogram& h) {
    m_histogram = h;
    update();
}

void HistogramView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(24, 24, 24));
    int peak = 1;
    for (const auto& c : m_histogram) peak = std::max(peak, *std::max_element(c.begin(), c.end()));
    const double top = std::log1p(peak);
    const QColor colours[3] = {QColor(255, 60, 60, 170), QColor(60, 220, 60, 170), QColor(80, 120, 255, 170)};
    p.setRenderHint(QPainter::Antialiasing);
    for (int ch = 0; ch < 3; ++ch) {
        QPainterPath path;
        path.moveTo(0, height());
        for (int i = 0; i < 256; ++i) {
            const double x = i * (width() - 1) / 255.0;
            const double y = height() - height() * std::log1p(m_histogram[ch][i]) / top;
            path.lineTo(x, y);
        }
        path.lineTo(width(), height());
        p.fillPath(path, colours[ch]);
    }
    // The clipping level: what lies right of it is painted red in the frame.
    const double clipX = kClipLevel * (width() - 1) / 255.0;
    p.setPen(QPen(QColor(255, 255, 255, 120), 1, Qt::DashLine));
    p.drawLine(QPointF(clipX, 0), QPointF(clipX, height()));
}

}  // namespace relume::studio
