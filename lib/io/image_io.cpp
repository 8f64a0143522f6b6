#include "io/image_io.h"

#include <libraw/libraw.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string_view>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/atomic_file.h"
#include "model/color.h"

namespace relume::io {
namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& p) {
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

bool isRawExtension(const std::string& ext) {
    return ext == ".nef" || ext == ".cr2" || ext == ".arw" || ext == ".dng";
}

// libjpeg decodes a truncated JPEG "successfully" with grey rows at the bottom, so check that the
// file ends with the End-Of-Image marker (allowing trailing padding).
bool jpegLooksComplete(const std::string& bytes) {
    std::size_t end = bytes.size();
    while (end > 2 && (bytes[end - 1] == '\0' || bytes[end - 1] == '\n' || bytes[end - 1] == '\r'))
        --end;
    return end >= 4 && static_cast<unsigned char>(bytes[end - 2]) == 0xFF &&
           static_cast<unsigned char>(bytes[end - 1]) == 0xD9;
}

const std::array<float, 256>& srgb8Table() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i) t[i] = model::srgbToLinear(i / 255.0f);
        return t;
    }();
    return table;
}

cv::Mat toLinearRgb(const cv::Mat& decodedBgr) {
    cv::Mat bgr;
    if (decodedBgr.channels() == 1) cv::cvtColor(decodedBgr, bgr, cv::COLOR_GRAY2BGR);
    else if (decodedBgr.channels() == 4) cv::cvtColor(decodedBgr, bgr, cv::COLOR_BGRA2BGR);
    else bgr = decodedBgr;
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    cv::Mat out(rgb.size(), CV_32FC3);
    if (rgb.depth() == CV_8U) {
        const auto& lut = srgb8Table();
        for (int y = 0; y < rgb.rows; ++y) {
            const auto* src = rgb.ptr<unsigned char>(y);
            auto* dst = out.ptr<float>(y);
            for (int i = 0; i < rgb.cols * 3; ++i) dst[i] = lut[src[i]];
        }
    } else if (rgb.depth() == CV_16U) {
        rgb.convertTo(out, CV_32FC3, 1.0 / 65535.0);
    } else {
        rgb.convertTo(out, CV_32FC3);
    }
    return out;
}

Expected<LinearImage> loadRaw(const fs::path& path) {
    LibRaw raw;
    raw.imgdata.params.output_bps = 16;
    raw.imgdata.params.gamm[0] = 1.0;  // linear output
    raw.imgdata.params.gamm[1] = 1.0;
    raw.imgdata.params.no_auto_bright = 1;
    raw.imgdata.params.use_camera_wb = 1;
    raw.imgdata.params.output_color = 1;  // sRGB primaries, linear
    // Bilinear demosaicing: twice as fast as AHD, and the fit averages many pixels per vertex,
    // so AHD's sharper edges buy nothing here (docs/method.md "Images").
    raw.imgdata.params.user_qual = 0;
    const std::string name = path.string();
    int rc = raw.open_file(name.c_str());
    if (rc != LIBRAW_SUCCESS)
        return fail(name + ": cannot read the RAW file (" + libraw_strerror(rc) + ")");
    if ((rc = raw.unpack()) != LIBRAW_SUCCESS || (rc = raw.dcraw_process()) != LIBRAW_SUCCESS)
        return fail(name + ": cannot decode the RAW file (" + libraw_strerror(rc) + ")");
    libraw_processed_image_t* img = raw.dcraw_make_mem_image(&rc);  // applies the orientation
    if (!img || img->colors != 3 || img->bits != 16) {
        if (img) LibRaw::dcraw_clear_mem(img);
        return fail(name + ": the RAW decoder gave no 16-bit RGB image");
    }
    cv::Mat rgb16(img->height, img->width, CV_16UC3, img->data);
    LinearImage out;
    rgb16.convertTo(out.rgb, CV_32FC3, 1.0 / 65535.0);
    out.sourceBits = 16;
    LibRaw::dcraw_clear_mem(img);
    return out;
}

Expected<std::string> readImageBytes(const fs::path& path) {
    auto bytes = readFile(path);
    if (!bytes) return bytes;
    if (bytes->empty()) return fail(path.string() + ": the file is empty");
    const auto* b = reinterpret_cast<const unsigned char*>(bytes->data());
    const bool jpeg = bytes->size() > 3 && b[0] == 0xFF && b[1] == 0xD8;
    if (jpeg && !jpegLooksComplete(*bytes))
        return fail(path.string() + ": the JPEG is truncated (no end-of-image marker); copy it again from the camera");
    return bytes;
}

Status encodeAndWrite(const fs::path& path, const cv::Mat& bgr, const std::string& ext) {
    std::vector<unsigned char> buffer;
    try {
        if (!cv::imencode(ext, bgr, buffer)) return fail(path.string() + ": cannot encode image");
    } catch (const cv::Exception& e) {
        return fail(path.string() + ": cannot encode image (" + e.what() + ")");
    }
    return writeFileAtomic(path, std::string_view(reinterpret_cast<const char*>(buffer.data()), buffer.size()));
}

// Width and height from a PNG's IHDR or a JPEG's frame header, without decoding: to tell an image
// that is too large for the decoder from one that is corrupt.
std::optional<std::pair<std::uint32_t, std::uint32_t>> headerSize(const std::string& b) {
    auto byte = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(b[i])); };
    auto be32 = [&](std::size_t i) { return byte(i) << 24 | byte(i + 1) << 16 | byte(i + 2) << 8 | byte(i + 3); };
    static const char kPng[] = "\x89PNG\r\n\x1a\n";
    if (b.size() >= 24 && std::equal(kPng, kPng + 8, b.begin()) && std::string_view(b.data() + 12, 4) == "IHDR")
        return std::pair{be32(16), be32(20)};
    if (b.size() < 4 || byte(0) != 0xFF || byte(1) != 0xD8) return std::nullopt;
    for (std::size_t i = 2; i + 9 < b.size();) {  // JPEG: markers, each with its length, up to a frame header
        if (byte(i) != 0xFF) return std::nullopt;
        const std::uint32_t marker = byte(i + 1);
        const std::size_t length = byte(i + 2) << 8 | byte(i + 3);
        const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
        if (frame) return std::pair{byte(i + 7) << 8 | byte(i + 8), byte(i + 5) << 8 | byte(i + 6)};
        if (length < 2) return std::nullopt;
        i += 2 + length;
    }
    return std::nullopt;
}

// What a failed decode means: the image's size when its header says it is beyond what OpenCV
// decodes (CV_IO_MAX_IMAGE_PIXELS, 2^30 pixels by default), else a corrupt file.
std::string decodeFailure(const fs::path& path, const std::string& bytes) {
    constexpr double kMaxPixels = 1073741824.0;
    if (const auto size = headerSize(bytes)) {
        const double pixels = static_cast<double>(size->first) * size->second;
        if (pixels > kMaxPixels)
            return path.string() + ": the image is " + std::to_string(size->first) + "×" + std::to_string(size->second) +
                   " pixels (" + std::to_string(std::lround(pixels / 1e6)) + " megapixels), more than Relume decodes (" +
                   std::to_string(std::lround(kMaxPixels / 1e6)) + " megapixels): reduce it before adding it";
    }
    return path.string() + ": cannot decode the image (corrupt or not an image)";
}

}  // namespace

bool isSupportedImageExtension(const fs::path& path) {
    const std::string ext = lowerExtension(path);
    return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" || ext == ".tiff" ||
           isRawExtension(ext);
}

Expected<LinearImage> loadLinearImage(const fs::path& path) {
    const std::string ext = lowerExtension(path);
    if (!isSupportedImageExtension(path))
        return fail(path.string() + ": unsupported image format (use JPEG, PNG, TIFF, NEF, CR2, ARW or DNG)");
    if (isRawExtension(ext)) {
        std::error_code ec;
        if (!fs::exists(path, ec)) return fail(path.string() + ": file not found");
        return loadRaw(path);
    }
    auto bytes = readImageBytes(path);
    if (!bytes) return std::unexpected(bytes.error());
    cv::Mat decoded;
    try {
        const cv::Mat buf(1, static_cast<int>(bytes->size()), CV_8U, bytes->data());
        // ANYDEPTH keeps 16 bits; without IMREAD_UNCHANGED OpenCV applies the EXIF orientation.
        decoded = cv::imdecode(buf, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR);
    } catch (const cv::Exception&) {
        decoded.release();
    }
    if (decoded.empty()) return fail(decodeFailure(path, *bytes));
    LinearImage out;
    out.sourceBits = decoded.depth() == CV_16U ? 16 : 8;
    out.rgb = toLinearRgb(decoded);
    return out;
}

cv::Mat toSrgb8(const cv::Mat& linear) {
    CV_Assert(linear.depth() == CV_32F && (linear.channels() == 3 || linear.channels() == 4));
    const int ch = linear.channels();
    cv::Mat out8(linear.size(), CV_8UC(ch));
    for (int y = 0; y < linear.rows; ++y) {
        const float* src = linear.ptr<float>(y);
        unsigned char* dst = out8.ptr<unsigned char>(y);
        for (int x = 0; x < linear.cols; ++x) {
            for (int c = 0; c < 3; ++c)
                dst[x * ch + c] = static_cast<unsigned char>(
                    std::lround(model::linearToSrgb(src[x * ch + c]) * 255.0f));
            if (ch == 4)
                dst[x * ch + 3] = static_cast<unsigned char>(
                    std::lround(std::clamp(src[x * ch + 3], 0.0f, 1.0f) * 255.0f));
        }
    }
    return out8;
}

Status writeSrgbPng(const fs::path& path, const cv::Mat& linear) { return writePng8(path, toSrgb8(linear)); }

Status writePng8(const fs::path& path, const cv::Mat& rgb8) {
    cv::Mat bgr;
    cv::cvtColor(rgb8, bgr, rgb8.channels() == 4 ? cv::COLOR_RGBA2BGRA : cv::COLOR_RGB2BGR);
    return encodeAndWrite(path, bgr, ".png");
}

Status writeLinear16(const fs::path& path, const cv::Mat& linear) {
    CV_Assert(linear.type() == CV_32FC3);
    cv::Mat rgb16, bgr16;
    linear.convertTo(rgb16, CV_16UC3, 65535.0);
    cv::cvtColor(rgb16, bgr16, cv::COLOR_RGB2BGR);
    const std::string ext = lowerExtension(path);
    return encodeAndWrite(path, bgr16, ext == ".tif" || ext == ".tiff" ? ".tiff" : ".png");
}

}  // namespace relume::io
