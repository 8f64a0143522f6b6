#pragma once
// A view's colour correction from a colour chart (docs/method.md "Colour calibration"): linear camera
// RGB in, linear sRGB (D65) out, as out = matrix · in + offset (after an optional tone curve). The per-channel model has a
// diagonal matrix (the paper's gain and offset per channel); the matrix model a full 3×3. It is
// applied to every photo of the view before its samples enter the fit, and to control photos
// before they are compared with renders.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace relume::model {

enum class ColorModel { Channel, Matrix };
// Where the fit measures its error: linear sRGB values, or CIE Lab (D50) of them.
enum class ColorFitSpace { Linear, Lab };
// The photos' tone curve: none (they are sRGB-encoded or linear, as their format says), or a
// power per channel fitted on the chart's neutral patches, for cameras whose images are not
// (industrial cameras writing linear data into JPEG, custom picture styles).
enum class ToneCurve { None, Gamma };

struct ColorCorrection {
    ColorModel model = ColorModel::Channel;
    ColorFitSpace space = ColorFitSpace::Linear;
    Eigen::Matrix3f matrix = Eigen::Matrix3f::Identity();
    Eigen::Vector3f offset = Eigen::Vector3f::Zero();
    ToneCurve curve = ToneCurve::None;
    Eigen::Vector3f gamma = Eigen::Vector3f::Ones();  // per channel; used with ToneCurve::Gamma
    std::string chartFile;   // the chart photo, relative to the project folder
    int chartPhoto = 0;      // the project photo it is, or 0 for a separate chart photo
    std::string reference;   // reference values used: "xrite", "babelcolor" or a file name
    double deltaEBefore = 0, deltaEAfter = 0;  // mean CIEDE2000 over the usable patches
    int patchesUsed = 0;
    // The chart in the view's photos: its four outer corners (pixels), masked out of every
    // projection of the view when maskChart (the chart stayed in the scene).
    std::array<Eigen::Vector2f, 4> chartCorners{};
    bool maskChart = false;

    // out = matrix · in^gamma + offset (in clamped at 0 before the power).
    Eigen::Vector3f apply(const Eigen::Vector3f& rgb) const {
        if (curve == ToneCurve::None) return matrix * rgb + offset;
        const Eigen::Vector3f in = rgb.cwiseMax(0.0f).array().pow(gamma.array()).matrix();
        return matrix * in + offset;
    }
};

const char* colorModelName(ColorModel m);       // "channel" | "matrix"
const char* colorFitSpaceName(ColorFitSpace s);  // "linear" | "lab"
std::optional<ColorModel> parseColorModel(std::string_view s);
std::optional<ColorFitSpace> parseColorFitSpace(std::string_view s);
const char* toneCurveName(ToneCurve c);  // "none" | "gamma"
std::optional<ToneCurve> parseToneCurve(std::string_view s);

}  // namespace relume::model
