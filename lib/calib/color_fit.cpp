#include "calib/color_fit.h"

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "calib/color_science.h"

#include <cstdio>

namespace relume::calib {
namespace {

using model::ColorModel;

// Parameters: channel model (gain, offset) × 3; matrix model 9 matrix entries (row-major) + 3 offsets.
int parameterCount(ColorModel m) { return m == ColorModel::Channel ? 6 : 12; }

void unpack(const Eigen::VectorXd& p, ColorModel m, Eigen::Matrix3d& matrix, Eigen::Vector3d& offset) {
    matrix.setZero();
    if (m == ColorModel::Channel) {
        for (int ch = 0; ch < 3; ++ch) {
            matrix(ch, ch) = p[2 * ch];
            offset[ch] = p[2 * ch + 1];
        }
        return;
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) matrix(r, c) = p[3 * r + c];
    offset = p.tail<3>();
}

Eigen::VectorXd pack(const Eigen::Matrix3d& matrix, const Eigen::Vector3d& offset, ColorModel m) {
    Eigen::VectorXd p(parameterCount(m));
    if (m == ColorModel::Channel) {
        for (int ch = 0; ch < 3; ++ch) p.segment<2>(2 * ch) << matrix(ch, ch), offset[ch];
        return p;
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) p[3 * r + c] = matrix(r, c);
    p.tail<3>() = offset;
    return p;
}

// Least squares on linear values: per output channel, [inputs 1] · x = reference.
void fitLinear(const std::vector<Eigen::Vector3d>& in, const std::vector<Eigen::Vector3d>& ref, ColorModel m,
               Eigen::Matrix3d& matrix, Eigen::Vector3d& offset) {
    const int n = static_cast<int>(in.size());
    matrix.setZero();
    for (int ch = 0; ch < 3; ++ch) {
        const int k = m == ColorModel::Channel ? 2 : 4;
        Eigen::MatrixXd a(n, k);
        Eigen::VectorXd b(n);
        for (int i = 0; i < n; ++i) {
            if (m == ColorModel::Channel) a.row(i) << in[i][ch], 1.0;
            else a.row(i) << in[i].x(), in[i].y(), in[i].z(), 1.0;
            b[i] = ref[i][ch];
        }
        const Eigen::VectorXd x = a.colPivHouseholderQr().solve(b);
        if (m == ColorModel::Channel) matrix(ch, ch) = x[0];
        else matrix.row(ch) = x.head<3>().transpose();
        offset[ch] = x[k - 1];
    }
}

// Lab residuals of the corrected patches, for Levenberg–Marquardt.
struct LabResiduals {
    using Scalar = double;
    enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
    using InputType = Eigen::VectorXd;
    using ValueType = Eigen::VectorXd;
    using JacobianType = Eigen::MatrixXd;

    const std::vector<Eigen::Vector3d>* in;
    const std::vector<Eigen::Vector3d>* refLab;
    ColorModel model;

    int inputs() const { return parameterCount(model); }
    int values() const { return static_cast<int>(3 * in->size()); }
    int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& residual) const {
        Eigen::Matrix3d matrix;
        Eigen::Vector3d offset;
        unpack(p, model, matrix, offset);
        for (std::size_t i = 0; i < in->size(); ++i)
            residual.segment<3>(3 * static_cast<Eigen::Index>(i)) =
                linearSrgbToLabD50(matrix * (*in)[i] + offset) - (*refLab)[i];
        return 0;
    }
};

// Per channel, the power γ and gain g with reference ≈ g · measured^γ on the usable neutral
// patches (19–24), by least squares in logarithms; 1 where fewer than four can be used.
Eigen::Vector3d neutralGamma(const ChartMeasurement& chart, const ChartReference& reference) {
    Eigen::Vector3d gamma = Eigen::Vector3d::Ones();
    for (int ch = 0; ch < 3; ++ch) {
        Eigen::MatrixXd a(6, 2);
        Eigen::VectorXd b(6);
        int n = 0;
        for (int i = 18; i < kChartPatches; ++i) {
            const double m = chart.patches[i].linear[ch], r = reference.linear[i][ch];
            if (!chart.patches[i].usable || m <= 0 || r <= 0) continue;
            a.row(n) << std::log(m), 1.0;
            b[n] = std::log(r);
            ++n;
        }
        if (n < 4) continue;
        const Eigen::Vector2d x = a.topRows(n).colPivHouseholderQr().solve(b.head(n));
        gamma[ch] = std::clamp(x[0], 0.2, 5.0);
    }
    return gamma;
}

}  // namespace

Expected<ColorFit> fitColorCorrection(const ChartMeasurement& chart, const ChartReference& reference,
                                      model::ColorModel colorModel, model::ColorFitSpace space,
                                      model::ToneCurve curve) {
    model::ColorCorrection shape;  // the tone curve, applied before the fitted matrix
    shape.curve = curve;
    const Eigen::Vector3d gammaFound = neutralGamma(chart, reference);
    if (curve == model::ToneCurve::Gamma) shape.gamma = gammaFound.cast<float>();
    auto toned = [&](const Eigen::Vector3d& m) -> Eigen::Vector3d { return shape.apply(m.cast<float>()).cast<double>(); };
    std::vector<Eigen::Vector3d> in, refLinear, refLab;
    for (int i = 0; i < kChartPatches; ++i) {
        if (!chart.patches[i].usable) continue;
        in.push_back(toned(chart.patches[i].linear));
        refLinear.push_back(reference.linear[i]);
        refLab.push_back(reference.lab[i]);
    }
    // Twelve patches spread over the chart pin down 12 unknowns with room to spare.
    if (in.size() < 12)
        return fail("only " + std::to_string(in.size()) + " usable patches; at least 12 are needed for a trustworthy fit");

    Eigen::Matrix3d matrix;
    Eigen::Vector3d offset;
    fitLinear(in, refLinear, colorModel, matrix, offset);
    if (space == model::ColorFitSpace::Lab) {
        LabResiduals residuals{&in, &refLab, colorModel};
        Eigen::NumericalDiff<LabResiduals> numeric(residuals);
        Eigen::LevenbergMarquardt<Eigen::NumericalDiff<LabResiduals>> lm(numeric);
        Eigen::VectorXd p = pack(matrix, offset, colorModel);
        lm.minimize(p);
        unpack(p, colorModel, matrix, offset);
    }
    if (!matrix.allFinite() || !offset.allFinite() || matrix.determinant() <= 0 ||
        (colorModel == ColorModel::Channel && matrix.diagonal().minCoeff() <= 0))
        return fail("the measured patches do not follow the chart's reference (the fitted correction inverts a "
                    "colour); is the chart a ColorChecker Classic, evenly lit and unobstructed?");

    ColorFit fit;
    auto& c = fit.correction;
    c.model = colorModel;
    c.space = space;
    c.curve = curve;
    c.gamma = shape.gamma;
    fit.neutralGamma = gammaFound;
    if (curve == model::ToneCurve::None && (gammaFound.minCoeff() < 0.8 || gammaFound.maxCoeff() > 1.25)) {
        char text[200];
        std::snprintf(text, sizeof text, "the neutral patches are not linear in the photo (powers %.2f, %.2f, %.2f "
                      "map them onto the reference): it may not be sRGB-encoded; the gamma tone curve will fit better",
                      gammaFound.x(), gammaFound.y(), gammaFound.z());
        fit.notes.push_back(text);
    }
    c.matrix = matrix.cast<float>();
    c.offset = offset.cast<float>();
    c.reference = reference.name;
    for (int i = 0; i < kChartPatches; ++i) {
        PatchColor& p = fit.patches[i];
        p.measured = chart.patches[i].linear;
        p.reference = reference.linear[i];
        p.used = chart.patches[i].usable;
        p.corrected = matrix * toned(p.measured) + offset;
        p.deltaEBefore = ciede2000(linearSrgbToLabD50(p.measured), reference.lab[i]);
        p.deltaEAfter = ciede2000(linearSrgbToLabD50(p.corrected), reference.lab[i]);
        if (!p.used) continue;
        ++c.patchesUsed;
        c.deltaEBefore += p.deltaEBefore;
        c.deltaEAfter += p.deltaEAfter;
    }
    c.deltaEBefore /= c.patchesUsed;
    c.deltaEAfter /= c.patchesUsed;
    return fit;
}

}  // namespace relume::calib
