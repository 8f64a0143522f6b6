#pragma once
// Pixel statistics for the sphere outline search: luminance and brightest channel, quantiles,
// noise, the boost that lifts a faint rim, bilinear samples. Internal to calib (the API is
// calib/sphere_outline.h).
#include <opencv2/core.hpp>
#include <vector>

namespace relume::calib::detail {

// Rec. 709 luminance of a linear photo (R, G, B order), as CV_32F. Integer photos are taken as
// linear and scaled to [0, 1]; only the relative brightness matters here.
cv::Mat luminance(const cv::Mat& photo);

// The brightest channel of a linear photo, as CV_32F. The rim of a chrome ball often differs from
// the background by one code value in one channel only (a coloured reflection at grazing
// incidence); luminance weights such an edge down until it hides in the shoulder of a stronger
// reflection edge next to it, the brightest channel keeps it.
cv::Mat brightness(const cv::Mat& photo);

double median(std::vector<double> v);

// The q-quantile of a float image; large images are subsampled (a quantile needs no more).
float quantile(const cv::Mat& img, double q);

// Pixel noise of a float image: the MAD of differences between horizontal neighbours (edges are
// too rare to move the median), as a standard deviation.
double noiseSigma(const cv::Mat& img);

// Chrome spheres photographed for light calibration are exposed for the highlight, so the body and
// the rim sit a few codes above black. Normalising by a high quantile (clipping the highlight) and
// applying a display gamma lifts the faint rim to a contrast the edge search can use. Below three
// times the noise the curve is linear: a pure power law has infinite gain at black and would turn
// sensor noise in the background into edges. `linear`, when given, receives the normalised image
// before the gamma. Returns false when the image is black.
bool boostInPlace(cv::Mat& lum, double q, cv::Mat* linear = nullptr);

// Bilinear sample of a CV_32F image; false outside the pixel centres.
bool sampleBilinear(const cv::Mat& img, double x, double y, double& value);

}  // namespace relume::calib::detail
