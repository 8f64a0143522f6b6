#include "model/reflectance.h"

namespace relume::model {

std::string_view modelName(ReflectanceModel m) {
    return m == ReflectanceModel::Cubic ? "cubic" : "cos-cubic";
}

std::optional<ReflectanceModel> parseModel(std::string_view name) {
    if (name == "cubic") return ReflectanceModel::Cubic;
    if (name == "cos-cubic") return ReflectanceModel::CosCubic;
    return std::nullopt;
}

}  // namespace relume::model
