#pragma once
// What an operator checks on a frame before and after the shot: clipped pixels (painted red, so
// that a blown highlight on the object shows at once) and the RGB histogram.
#include <QImage>
#include <QWidget>
#include <array>
#include <vector>

namespace relume::studio {

// A pixel is clipped when any channel reaches this 8-bit value.
constexpr int kClipLevel = 250;

// The frame with its clipped pixels red; `clipped` gets their share of the frame (0..1).
QImage withClipping(const QImage& frame, double* clipped = nullptr);

// 256 bins per channel (R, G, B) of an 8-bit frame.
using Histogram = std::array<std::vector<int>, 3>;
Histogram rgbHistogram(const QImage& frame);

// The three channels' curves, each bin's height relative to the largest bin (log scale, so that
// the few clipped pixels still show beside the many dark ones).
class HistogramView : public QWidget {
    Q_OBJECT
public:
    explicit HistogramView(QWidget* parent = nullptr);
    void setHistogram(const Histogram& h);
    const Histogram& histogram() const { return m_histogram; }
    QSize sizeHint() const override { return {256, 80}; }

protected:
    void paintEvent(QPaintEvent* e) override;

private:
    Histogram m_histogram;
};

}  // namespace relume::studio
