// Pixel conversion against known pixel values (ITU-R BT.601, limited range).
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <camploc/hal/pixel_convert.h>

namespace camploc::hal {
namespace {

using ::testing::HasSubstr;

// Two pixels per YUYV macropixel, both given the same Y.
std::vector<std::uint8_t> yuyvOf(std::initializer_list<std::array<int, 3>> yuvPairs) {
    std::vector<std::uint8_t> out;
    for (const auto& [y, u, v] : yuvPairs) {
        out.insert(out.end(), {static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(u),
                               static_cast<std::uint8_t>(y), static_cast<std::uint8_t>(v)});
    }
    return out;
}

void expectBgrNear(const cv::Mat& img, int x, int y, cv::Vec3i expected, int tolerance) {
    const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(p[c], expected[c], tolerance)
            << "pixel (" << x << "," << y << ") channel " << c << ": expected BGR (" << expected[0]
            << "," << expected[1] << "," << expected[2] << "), got (" << int(p[0]) << ","
            << int(p[1]) << "," << int(p[2]) << ")";
    }
}

TEST(PixelConvert, YuyvKnownColoursBt601) {
    // White, black, red, mid grey, blue (BT.601 limited-range YUV).
    const std::vector<std::uint8_t> data =
        yuyvOf({{235, 128, 128}, {16, 128, 128}, {81, 90, 240}, {126, 128, 128}, {41, 240, 110}});
    Result<cv::Mat> img = convertYuyv(data, 10, 1, 0, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    ASSERT_EQ(img->type(), CV_8UC3);
    ASSERT_EQ(img->cols, 10);
    expectBgrNear(*img, 0, 0, {255, 255, 255}, 2);
    expectBgrNear(*img, 1, 0, {255, 255, 255}, 2);
    expectBgrNear(*img, 2, 0, {0, 0, 0}, 2);
    expectBgrNear(*img, 4, 0, {0, 0, 254}, 3);
    expectBgrNear(*img, 6, 0, {128, 128, 128}, 2);
    expectBgrNear(*img, 8, 0, {255, 0, 0}, 4);
}

TEST(PixelConvert, YuyvToGreyIsTheLumaPlane) {
    const std::vector<std::uint8_t> data = yuyvOf({{200, 10, 250}, {17, 128, 128}});
    Result<cv::Mat> img = convertYuyv(data, 4, 1, 0, OutputFormat::kGray8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    ASSERT_EQ(img->type(), CV_8UC1);
    EXPECT_EQ(img->at<std::uint8_t>(0, 0), 200);
    EXPECT_EQ(img->at<std::uint8_t>(0, 1), 200);
    EXPECT_EQ(img->at<std::uint8_t>(0, 2), 17);
}

TEST(PixelConvert, YuyvHonoursRowStride) {
    // 2x2 image, rows padded to 8 bytes; the padding must be ignored.
    std::vector<std::uint8_t> data = {235, 128, 235, 128, 99, 99, 99, 99, 16, 128, 16, 128};
    Result<cv::Mat> img = convertYuyv(data, 2, 2, 8, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    expectBgrNear(*img, 1, 0, {255, 255, 255}, 2);
    expectBgrNear(*img, 0, 1, {0, 0, 0}, 2);
}

TEST(PixelConvert, YuyvRejectsOddWidthAndShortBuffers) {
    const std::vector<std::uint8_t> data(12, 128);
    Result<cv::Mat> odd = convertYuyv(data, 3, 2, 0, OutputFormat::kBgr8);
    ASSERT_FALSE(odd.ok()) << "an odd width must be rejected";
    EXPECT_THAT(odd.error().message, HasSubstr("odd"));
    Result<cv::Mat> shortBuf = convertYuyv(data, 4, 2, 0, OutputFormat::kBgr8);
    ASSERT_FALSE(shortBuf.ok()) << "12 bytes cannot hold a 4x2 YUYV frame (16 bytes)";
    EXPECT_EQ(shortBuf.error().code, ErrorCode::kCorrupt);
    EXPECT_THAT(shortBuf.error().message, HasSubstr("needs 16"));
}

TEST(PixelConvert, Rgb24SwapsToBgrExactly) {
    const std::vector<std::uint8_t> data = {10, 20, 30, 200, 100, 0};
    Result<cv::Mat> img = convertRgb24(data, 2, 1, 0, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(img->at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));
    EXPECT_EQ(img->at<cv::Vec3b>(0, 1), cv::Vec3b(0, 100, 200));
}

TEST(PixelConvert, Bgr24IsCopiedAndOwnsItsPixels) {
    std::vector<std::uint8_t> data = {10, 20, 30, 200, 100, 0};
    Result<cv::Mat> img = convertBgr24(data, 2, 1, 0, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    data[0] = 99;  // the device buffer is reused; the frame must not change
    EXPECT_EQ(img->at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
    EXPECT_EQ(img->at<cv::Vec3b>(0, 1), cv::Vec3b(200, 100, 0));
}

TEST(PixelConvert, RgbToGreyUsesBt601Weights) {
    // Pure red, green, blue: 0.299, 0.587, 0.114 of 255.
    const std::vector<std::uint8_t> data = {255, 0, 0, 0, 255, 0, 0, 0, 255};
    Result<cv::Mat> img = convertRgb24(data, 3, 1, 0, OutputFormat::kGray8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_NEAR(img->at<std::uint8_t>(0, 0), 76, 1);
    EXPECT_NEAR(img->at<std::uint8_t>(0, 1), 150, 1);
    EXPECT_NEAR(img->at<std::uint8_t>(0, 2), 29, 1);
}

TEST(PixelConvert, GreyReplicatesIntoBgrAndKeepsGrey) {
    const std::vector<std::uint8_t> data = {0, 77, 255, 99, 3, 4, 5};  // stride 4, 99 = padding
    Result<cv::Mat> bgr = convertGrey(data, 3, 2, 4, OutputFormat::kBgr8);
    ASSERT_TRUE(bgr.ok()) << bgr.error().message;
    EXPECT_EQ(bgr->at<cv::Vec3b>(0, 1), cv::Vec3b(77, 77, 77));
    EXPECT_EQ(bgr->at<cv::Vec3b>(1, 2), cv::Vec3b(5, 5, 5));
    Result<cv::Mat> grey = convertGrey(data, 3, 2, 4, OutputFormat::kGray8);
    ASSERT_TRUE(grey.ok()) << grey.error().message;
    EXPECT_EQ(grey->at<std::uint8_t>(1, 0), 3);
    EXPECT_EQ(grey->at<std::uint8_t>(0, 2), 255);
}

TEST(PixelConvert, MjpegDecodesAJpegFrame) {
    cv::Mat src(16, 16, CV_8UC3, cv::Scalar(40, 120, 200));
    std::vector<std::uint8_t> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", src, jpeg, {cv::IMWRITE_JPEG_QUALITY, 100}));
    Result<cv::Mat> img = decodeMjpeg(jpeg, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    ASSERT_EQ(img->size(), src.size());
    expectBgrNear(*img, 8, 8, {40, 120, 200}, 3);
}

TEST(PixelConvert, CorruptMjpegIsAnErrorNotACrash) {
    std::vector<std::uint8_t> garbage(200, 0x55);
    Result<cv::Mat> a = decodeMjpeg(garbage, OutputFormat::kBgr8);
    ASSERT_FALSE(a.ok()) << "bytes without a JPEG marker must be rejected";
    EXPECT_EQ(a.error().code, ErrorCode::kCorrupt);
    garbage[0] = 0xFF;
    garbage[1] = 0xD8;  // a marker, then nonsense
    Result<cv::Mat> b = decodeMjpeg(garbage, OutputFormat::kBgr8);
    ASSERT_FALSE(b.ok()) << "a truncated JPEG must be rejected";
    EXPECT_EQ(b.error().code, ErrorCode::kCorrupt);
}

TEST(PixelConvert, ConvertFrameDispatchesAndRejectsAuto) {
    const std::vector<std::uint8_t> data = {1, 2, 3, 4, 5, 6};
    Result<cv::Mat> img = convertFrame(V4l2PixelFormat::kRgb24, data, 2, 1, 0, OutputFormat::kBgr8);
    ASSERT_TRUE(img.ok()) << img.error().message;
    EXPECT_EQ(img->at<cv::Vec3b>(0, 0), cv::Vec3b(3, 2, 1));
    EXPECT_FALSE(convertFrame(V4l2PixelFormat::kAuto, data, 2, 1, 0, OutputFormat::kBgr8).ok())
        << "an un-negotiated format must be an error";
}

TEST(PixelConvert, ToOutputFormatConvertsChannelsOnlyWhenNeeded) {
    cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(0, 0, 255));
    Result<cv::Mat> same = toOutputFormat(bgr, OutputFormat::kBgr8);
    ASSERT_TRUE(same.ok());
    EXPECT_EQ(same->data, bgr.data) << "no copy expected when the format already matches";
    Result<cv::Mat> grey = toOutputFormat(bgr, OutputFormat::kGray8);
    ASSERT_TRUE(grey.ok());
    EXPECT_NEAR(grey->at<std::uint8_t>(0, 0), 76, 1);
    EXPECT_FALSE(toOutputFormat(cv::Mat(), OutputFormat::kBgr8).ok());
}

}  // namespace
}  // namespace camploc::hal
