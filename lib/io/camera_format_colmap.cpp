#include "io/camera_format_detail.h"

#include <Eigen/Geometry>  // quaternions
#include <climits>
#include <cmath>
#include <map>

// COLMAP text model (cameras.txt + images.txt)
//
// From COLMAP's documentation (Output Format; Database Format: "the upper left image corner has
// coordinate (0, 0) and the center of the upper left most pixel has coordinate (0.5, 0.5)") and
// src/colmap/sensor/models.h:
//  - images.txt: IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME, then a POINTS2D line (maybe
//    empty); the quaternion (Hamilton, w first) and t map world → camera, camera looking down +z,
//    y down: the OpenCV frame. So R = quaternion matrix, t as given.
//  - intrinsics: cx_relume = cx − 0.5, cy_relume = cy − 0.5 (the pixel-centre shift); f, k, p as
//    OpenCV (COLMAP's OpenCVCameraModel::Distortion is OpenCV's formula term for term).

namespace relume::io::detail {

namespace {

struct ColmapModel {
    const char* name;
    std::size_t params;
    const char* list;
};
constexpr ColmapModel kColmapModels[] = {
    {"SIMPLE_PINHOLE", 3, "f, cx, cy"},
    {"PINHOLE", 4, "fx, fy, cx, cy"},
    {"SIMPLE_RADIAL", 4, "f, cx, cy, k"},
    {"RADIAL", 5, "f, cx, cy, k1, k2"},
    {"OPENCV", 8, "fx, fy, cx, cy, k1, k2, p1, p2"},
    {"FULL_OPENCV", 12, "fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6"},
};

struct ColmapPaths {
    fs::path cameras, images;
};

Expected<ColmapPaths> colmapPaths(const fs::path& given) {
    std::error_code ec;
    fs::path dir;
    if (fs::is_directory(given, ec)) dir = given;
    else if (given.filename() == "cameras.txt" || given.filename() == "images.txt") dir = given.parent_path();
    else if (given.filename() == "cameras.bin" || given.filename() == "images.bin") dir = given.parent_path();
    else
        return fail(given.string() + ": give COLMAP's cameras.txt, images.txt or the folder holding them");
    ColmapPaths p{dir / "cameras.txt", dir / "images.txt"};
    return p;
}

struct Line {
    int number;
    std::string_view text;
};

// Lines without the comments; CRLF tolerated. Blank lines are kept (an image's POINTS2D line may be empty).
std::vector<Line> dataLines(std::string_view text) {
    std::vector<Line> lines;
    int n = 0;
    std::size_t i = 0;
    while (i <= text.size()) {
        std::size_t j = text.find('\n', i);
        if (j == std::string_view::npos) j = text.size();
        std::string_view line = text.substr(i, j - i);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        ++n;
        const auto first = line.find_first_not_of(" \t");
        if (first == std::string_view::npos || line[first] != '#') lines.push_back({n, line});
        if (j == text.size()) break;
        i = j + 1;
    }
    return lines;
}

bool blank(std::string_view s) { return s.find_first_not_of(" \t") == std::string_view::npos; }

Expected<model::Camera> colmapIntrinsics(const std::string& where, std::string_view modelName,
                                         const std::vector<double>& p, int width, int height) {
    const ColmapModel* m = nullptr;
    for (const auto& k : kColmapModels)
        if (modelName == k.name) m = &k;
    if (!m)
        return fail(where + ": camera model " + std::string(modelName) +
                    " is not supported (Relume takes SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, and "
                    "FULL_OPENCV with k4 = k5 = k6 = 0); re-run COLMAP with one of these, or undistort the images "
                    "(colmap image_undistorter) for a PINHOLE model");
    if (p.size() != m->params)
        return fail(where + ": " + m->name + " takes " + std::to_string(m->params) + " parameters (" + m->list +
                    "), the line has " + std::to_string(p.size()));
    model::Camera c;
    c.width = width;
    c.height = height;
    const std::string_view name = m->name;
    const bool twoFocals = name == "PINHOLE" || name == "OPENCV" || name == "FULL_OPENCV";
    c.fx = p[0];
    c.fy = twoFocals ? p[1] : p[0];
    const std::size_t k = twoFocals ? 2 : 1;  // index of cx
    c.cx = p[k] - 0.5;
    c.cy = p[k + 1] - 0.5;
    if (name == "SIMPLE_RADIAL") c.dist = {p[3], 0, 0, 0, 0};
    if (name == "RADIAL") c.dist = {p[3], p[4], 0, 0, 0};
    if (name == "OPENCV") c.dist = {p[4], p[5], p[6], p[7], 0};
    if (name == "FULL_OPENCV") {
        if (p[9] != 0 || p[10] != 0 || p[11] != 0)
            return fail(where + ": FULL_OPENCV with k4, k5, k6 = " + num(p[9]) + ", " + num(p[10]) + ", " +
                        num(p[11]) + ": Relume's model stops at k3 (OpenCV's 5 terms); re-run COLMAP with the "
                        "OPENCV model or with k4..k6 fixed at 0");
        c.dist = {p[4], p[5], p[6], p[7], p[8]};
    }
    return c;
}

Expected<std::map<long, model::Camera>> readColmapCameras(const fs::path& file) {
    auto text = readFile(file);
    if (!text) return std::unexpected(text.error());
    std::map<long, model::Camera> cameras;
    for (const auto& [number, line] : dataLines(*text)) {
        if (blank(line)) continue;
        const std::string where = file.string() + ":" + std::to_string(number);
        const auto tok = splitWhitespace(line);
        long id = 0, w = 0, h = 0;
        if (tok.size() < 4 || !parseInteger(tok[0], id) || !parseInteger(tok[2], w) || !parseInteger(tok[3], h) ||
            w < 1 || h < 1 || w > INT_MAX || h > INT_MAX)
            return fail(where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[] (integers for the id and size)");
        std::vector<double> params;
        for (std::size_t i = 4; i < tok.size(); ++i) {
            double v = 0;
            if (!parseNumber(tok[i], v)) return fail(where + ": parameter \"" + std::string(tok[i]) + "\" is not a number");
            params.push_back(v);
        }
        auto c = colmapIntrinsics(where, tok[1], params, static_cast<int>(w), static_cast<int>(h));
        if (!c) return std::unexpected(c.error());
        if (!cameras.emplace(id, *c).second) return fail(where + ": CAMERA_ID " + std::to_string(id) + " is listed twice");
    }
    if (cameras.empty()) return fail(file.string() + ": no camera listed");
    return cameras;
}

std::string colmapCameraLine(long id, const model::Camera& c) {
    const double cx = c.cx + 0.5, cy = c.cy + 0.5;
    const auto& d = c.dist;
    std::string line = std::to_string(id) + " ";
    std::vector<double> p;
    if (!c.hasDistortion()) line += "PINHOLE", p = {c.fx, c.fy, cx, cy};
    else if (d[4] == 0) line += "OPENCV", p = {c.fx, c.fy, cx, cy, d[0], d[1], d[2], d[3]};
    else line += "FULL_OPENCV", p = {c.fx, c.fy, cx, cy, d[0], d[1], d[2], d[3], d[4], 0, 0, 0};
    appendWord(line, std::to_string(c.width));
    appendWord(line, std::to_string(c.height));
    for (double v : p) appendWord(line, num(v));
    return line + "\n";
}

}  // namespace

Expected<std::vector<NamedCamera>> importColmap(const fs::path& given) {
    auto paths = colmapPaths(given);
    if (!paths) return std::unexpected(paths.error());
    std::error_code ec;
    for (const auto& f : {paths->cameras, paths->images})
        if (!fs::exists(f, ec)) {
            fs::path bin = f;
            bin.replace_extension(".bin");
            if (fs::exists(bin, ec))
                return fail(bin.string() + ": a binary COLMAP model; convert it to text with colmap model_converter "
                            "--input_path DIR --output_path DIR --output_type TXT");
            return fail(f.string() + ": missing (a COLMAP text model is cameras.txt and images.txt side by side)");
        }
    auto cameras = readColmapCameras(paths->cameras);
    if (!cameras) return std::unexpected(cameras.error());
    auto text = readFile(paths->images);
    if (!text) return std::unexpected(text.error());
    const auto lines = dataLines(*text);
    std::vector<NamedCamera> out;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        if (blank(lines[i].text)) continue;
        const std::string where = paths->images.string() + ":" + std::to_string(lines[i].number);
        const auto tok = splitWhitespace(lines[i].text);
        long imageId = 0, cameraId = 0;
        double v[7];
        bool ok = tok.size() >= 10 && parseInteger(tok[0], imageId) && parseInteger(tok[8], cameraId);
        for (int k = 0; ok && k < 7; ++k) ok = parseNumber(tok[1 + k], v[k]);
        if (!ok) return fail(where + ": expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
        ++i;  // the POINTS2D line that follows every image line, possibly empty
        std::string name(tok[9]);
        for (std::size_t k = 10; k < tok.size(); ++k) appendWord(name, tok[k]);
        auto cam = cameras->find(cameraId);
        if (cam == cameras->end())
            return fail(where + ": image " + name + " uses CAMERA_ID " + std::to_string(cameraId) + ", which " +
                        paths->cameras.string() + " does not list");
        Eigen::Quaterniond q(v[0], v[1], v[2], v[3]);
        if (!(q.norm() > 1e-6)) return fail(where + ": the quaternion QW QX QY QZ is zero");
        if (std::abs(q.norm() - 1) > 1e-3)
            return fail(where + ": the quaternion QW QX QY QZ is not of unit length (" + num(q.norm()) + ")");
        model::Camera c = cam->second;
        c.R = q.normalized().toRotationMatrix();
        c.t = Eigen::Vector3d(v[4], v[5], v[6]);
        auto checkedCamera = checked(c, where);
        if (!checkedCamera) return std::unexpected(checkedCamera.error());
        out.push_back({baseName(name), *checkedCamera});
    }
    if (out.empty()) return fail(paths->images.string() + ": no image listed");
    return out;
}

// Where an export writes: into the folder given (created when missing), or beside a given
// cameras.txt / images.txt.
Expected<ColmapPaths> colmapExportPaths(const fs::path& given) {
    std::error_code ec;
    const bool named = given.filename() == "cameras.txt" || given.filename() == "images.txt";
    const fs::path dir = named ? given.parent_path() : given;
    if (!named && (given.extension() == ".txt" || (fs::exists(given, ec) && !fs::is_directory(given, ec))))
        return fail("cannot write the COLMAP model to " + given.string() +
                    ": a COLMAP text model is two files, cameras.txt and images.txt; give their folder (created "
                    "when missing) or a path ending in images.txt");
    if (!dir.empty() && !fs::is_directory(dir, ec)) {
        fs::create_directories(dir, ec);
        if (ec) return fail("cannot create the folder " + dir.string() + " for the COLMAP model (" + ec.message() + ")");
    }
    return ColmapPaths{dir / "cameras.txt", dir / "images.txt"};
}

Status exportColmap(const fs::path& given, const std::vector<NamedCamera>& cameras) {
    auto paths = colmapExportPaths(given);
    if (!paths) return std::unexpected(paths.error());
    std::string cams = "# Camera list with one line of data per camera:\n"
                       "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                       "# Number of cameras: " + std::to_string(cameras.size()) + "\n";
    std::string images = "# Image list with two lines of data per image:\n"
                         "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                         "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
                         "# Number of images: " + std::to_string(cameras.size()) + ", mean observations per image: 0\n";
    for (std::size_t i = 0; i < cameras.size(); ++i) {
        const auto& [image, c] = cameras[i];
        const std::string name = image.empty() ? "image" + std::to_string(i + 1) : image;
        if (name.find_first_of(" \t\r\n") != std::string::npos)
            return fail("image name \"" + name + "\" has spaces, which COLMAP's images.txt cannot hold");
        const long id = static_cast<long>(i) + 1;
        cams += colmapCameraLine(id, c);
        Eigen::Quaterniond q(c.R);
        q.normalize();
        if (q.w() < 0) q.coeffs() *= -1;  // COLMAP writes qw ≥ 0
        images += std::to_string(id) + " " + num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z()) +
                  " " + num(c.t.x()) + " " + num(c.t.y()) + " " + num(c.t.z()) + " " + std::to_string(id) + " " +
                  name + "\n\n";
    }
    if (auto st = writeFileAtomic(paths->cameras, cams); !st) return st;
    return writeFileAtomic(paths->images, images);
}

}  // namespace relume::io::detail
