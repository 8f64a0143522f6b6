#include "model/color_correction.h"

namespace relume::model {

const char* colorModelName(ColorModel m) { return m == ColorModel::Matrix ? "matrix" : "channel"; }

const char* colorFitSpaceName(ColorFitSpace s) { return s == ColorFitSpace::Lab ? "lab" : "linear"; }

std::optional<ColorModel> parseColorModel(std::string_view s) {
    if (s == "channel") return ColorModel::Channel;
    if (s == "matrix") return ColorModel::Matrix;
    return std::nullopt;
}

std::optional<ColorFitSpace> parseColorFitSpace(std::string_view s) {
    if (s == "linear") return ColorFitSpace::Linear;
    if (s == "lab") return ColorFitSpace::Lab;
    return std::nullopt;
}

const char* toneCurveName(ToneCurve c) { return c == ToneCurve::Gamma ? "gamma" : "none"; }

std::optional<ToneCurve> parseToneCurve(std::string_view s) {
    if (s == "none") return ToneCurve::None;
    if (s == "gamma") return ToneCurve::Gamma;
    return std::nullopt;
}

}  // namespace relume::model
