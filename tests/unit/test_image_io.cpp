#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "io/image_io.h"
#include "model/color.h"
#include "support/test_support.h"

using namespace relume;

namespace {
// A JPEG with an EXIF APP1 segment whose orientation tag is `orientation`.
std::string jpegWithOrientation(const cv::Mat& bgr, int orientation) {
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100});
    const unsigned char tiff[] = {'I', 'I', 42, 0, 8, 0, 0, 0,                  // header, IFD at 8
                                  1, 0,                                         // one entry
                                  0x12, 0x01, 3, 0, 1, 0, 0, 0,                 // orientation, SHORT, 1
                                  static_cast<unsigned char>(orientation), 0, 0, 0,
                                  0, 0, 0, 0};                                  // no next IFD
    std::string app1 = "Exif";
    app1.push_back('\0');
    app1.push_back('\0');
    app1.append(reinterpret_cast<const char*>(tiff), sizeof tiff);
    const std::size_t len = app1.size() + 2;
    std::string out;
    out.append(reinterpret_cast<const char*>(jpeg.data()), 2);  // SOI
    out.push_back(static_cast<char>(0xFF));
    out.push_back(static_cast<char>(0xE1));
    out.push_back(static_cast<char>(len >> 8));
    out.push_back(static_cast<char>(len & 0xFF));
    out += app1;
    out.append(reinterpret_cast<const char*>(jpeg.data()) + 2, jpeg.size() - 2);
    return out;
}
}  // namespace

TEST(ImageIo, EightBitIsLinearisedSixteenBitIsLinear) {
    test::TempDir dir;
    cv::Mat bgr8(4, 6, CV_8UC3, cv::Scalar(10, 128, 250));  // B, G, R
    ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), bgr8));
    auto a = io::loadLinearImage(dir / "a.png");
    ASSERT_TRUE(a) << a.error().message;
    const auto px = a->rgb.at<cv::Vec3f>(1, 1);
    EXPECT_NEAR(px[0], model::srgbToLinear(250 / 255.0f), 1e-6);  // R first
    EXPECT_NEAR(px[2], model::srgbToLinear(10 / 255.0f), 1e-6);
    EXPECT_EQ(a->sourceBits, 8);
    cv::Mat bgr16(4, 6, CV_16UC3, cv::Scalar(1000, 30000, 65535));
    for (const char* name : {"b.png", "b.tif"}) {
        ASSERT_TRUE(cv::imwrite((dir / name).string(), bgr16));
        auto b = io::loadLinearImage(dir / name);
        ASSERT_TRUE(b) << name << ": " << b.error().message;
        EXPECT_EQ(b->sourceBits, 16);
        EXPECT_NEAR(b->rgb.at<cv::Vec3f>(2, 3)[1], 30000 / 65535.0f, 1e-6) << name;
        EXPECT_NEAR(b->rgb.at<cv::Vec3f>(2, 3)[0], 1.0f, 1e-6) << name;
    }
}

TEST(ImageIo, ExifOrientationIsApplied) {
    test::TempDir dir;
    cv::Mat bgr(20, 40, CV_8UC3, cv::Scalar(0, 0, 0));
    bgr(cv::Rect(0, 0, 10, 20)).setTo(cv::Scalar(255, 255, 255));  // white left band
    test::writeText(dir / "r.jpg", jpegWithOrientation(bgr, 6));     // 6: rotate 90° clockwise
    auto img = io::loadLinearImage(dir / "r.jpg");
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->rgb.cols, 20);
    EXPECT_EQ(img->rgb.rows, 40);
    EXPECT_GT(img->rgb.at<cv::Vec3f>(2, 10)[0], 0.8f);   // the left band is now on top
    EXPECT_LT(img->rgb.at<cv::Vec3f>(37, 10)[0], 0.1f);
}

TEST(ImageIo, CorruptFilesGiveClearErrors) {
    test::TempDir dir;
    cv::Mat bgr(64, 64, CV_8UC3);
    cv::randu(bgr, 0, 255);
    std::vector<uchar> jpeg;
    cv::imencode(".jpg", bgr, jpeg);
    test::writeText(dir / "t.jpg", std::string(reinterpret_cast<char*>(jpeg.data()), jpeg.size() / 2));
    auto t = io::loadLinearImage(dir / "t.jpg");
    ASSERT_FALSE(t);
    EXPECT_NE(t.error().message.find("truncated"), std::string::npos);
    EXPECT_NE(t.error().message.find("t.jpg"), std::string::npos);
    test::writeText(dir / "g.png", "not a png");
    auto g = io::loadLinearImage(dir / "g.png");
    ASSERT_FALSE(g);
    EXPECT_NE(g.error().message.find("cannot decode"), std::string::npos);
    EXPECT_FALSE(io::loadLinearImage(dir / "absent.jpg"));
    test::writeText(dir / "bad.nef", "not raw");
    auto raw = io::loadLinearImage(dir / "bad.nef");
    ASSERT_FALSE(raw);
    EXPECT_NE(raw.error().message.find("RAW"), std::string::npos);
    EXPECT_FALSE(io::loadLinearImage(dir / "x.gif"));
}

TEST(ImageIo, WritesSrgbRgbaPng) {
    test::TempDir dir;
    cv::Mat rgba(2, 2, CV_32FC4, cv::Scalar(0.5, 0.2, 0.0, 1.0));
    rgba.at<cv::Vec4f>(1, 1) = cv::Vec4f(0, 0, 0, 0);
    ASSERT_TRUE(io::writeSrgbPng(dir / "o.png", rgba));
    cv::Mat back = cv::imread((dir / "o.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(back.type(), CV_8UC4);
    EXPECT_EQ(back.at<cv::Vec4b>(0, 0)[2], static_cast<uchar>(std::lround(model::linearToSrgb(0.5f) * 255)));
    EXPECT_EQ(back.at<cv::Vec4b>(1, 1)[3], 0);
    EXPECT_EQ(back.at<cv::Vec4b>(0, 0)[3], 255);
}

// An image larger than the decoder takes is called too large, with its size, not corrupt.
TEST(ImageIo, AnImageBeyondTheDecodersLimitIsCalledTooLargeWithItsSize) {
    test::TempDir dir;
    // A PNG whose IHDR says 60000×60000 (the rest of the file does not matter: it is refused first).
    std::string png("\x89PNG\r\n\x1a\n", 8);
    png += std::string("\0\0\0\x0dIHDR", 8);
    png += std::string("\0\0\xea\x60\0\0\xea\x60\x08\x02\0\0\0", 13);
    png += std::string(64, '\0');
    test::writeText(dir / "huge.png", png);
    auto huge = io::loadLinearImage(dir / "huge.png");
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().message.find("the image is 60000×60000 pixels (3600 megapixels), more than Relume decodes"),
              std::string::npos)
        << huge.error().message;
    // A JPEG whose frame header (SOF0, after an APP0) says 65000×40000.
    std::string jpeg("\xff\xd8\xff\xe0\x00\x10JFIF\0\x01\x01\0\0\x01\0\x01\0\0", 20);
    jpeg += std::string("\xff\xc0\x00\x11\x08\x9c\x40\xfd\xe8\x03\x01\x22\0\x02\x11\x01\x03\x11\x01", 19);
    jpeg += std::string(64, '\0') + "\xff\xd9";  // whole: its end-of-image marker is there
    test::writeText(dir / "huge.jpg", jpeg);
    auto hugeJpeg = io::loadLinearImage(dir / "huge.jpg");
    ASSERT_FALSE(hugeJpeg);
    EXPECT_NE(hugeJpeg.error().message.find("the image is 65000×40000 pixels (2600 megapixels)"), std::string::npos)
        << hugeJpeg.error().message;
    // A small corrupt file is still called corrupt.
    test::writeText(dir / "bad.png", png.substr(0, 8) + std::string(40, 'x'));
    auto bad = io::loadLinearImage(dir / "bad.png");
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("corrupt or not an image"), std::string::npos) << bad.error().message;
}
