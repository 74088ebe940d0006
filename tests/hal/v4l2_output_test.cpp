// The V4L2 output writer's host-side parts: BGR -> YUYV conversion (checked
// against BT.601 reference values and against the capture driver's decoder)
// and the errors of open(). Streaming into a real output node is tested by
// the bench (tests/qemu-bench/scenarios/20-v4l2-loop.sh) under qemu with vivid.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <camploc/hal/pixel_convert.h>
#include <camploc/hal/v4l2_output.h>

namespace camploc::hal {
namespace {

std::vector<std::uint8_t> toYuyv(const cv::Mat& bgr, std::size_t stride = 0) {
    const std::size_t rowBytes = static_cast<std::size_t>(bgr.cols) * 2;
    std::vector<std::uint8_t> out((stride == 0 ? rowBytes : stride) * bgr.rows, 0xAB);
    const Status s = convertBgrToYuyv(bgr, out, stride);
    EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.error().message);
    return out;
}

TEST(ConvertBgrToYuyv, Bt601LimitedRangeReferenceColours) {
    struct Case {
        cv::Vec3b bgr;
        int y, u, v;
    };
    // ITU-R BT.601 studio range: white Y 235, black Y 16, grey chroma 128;
    // saturated red Y 81 Cb 90 Cr 240, green Y 145 Cb 54 Cr 34, blue Y 41
    // Cb 240 Cr 110.
    const Case cases[] = {
        {{255, 255, 255}, 235, 128, 128}, {{0, 0, 0}, 16, 128, 128},   {{0, 0, 255}, 81, 90, 240},
        {{0, 255, 0}, 145, 54, 34},       {{255, 0, 0}, 41, 240, 110},
    };
    for (const Case& c : cases) {
        const cv::Mat img(2, 4, CV_8UC3, cv::Scalar(c.bgr[0], c.bgr[1], c.bgr[2]));
        const std::vector<std::uint8_t> y = toYuyv(img);
        EXPECT_NEAR(y[0], c.y, 1) << "Y of BGR " << c.bgr;
        EXPECT_NEAR(y[2], c.y, 1) << "Y of BGR " << c.bgr;
        EXPECT_NEAR(y[1], c.u, 1) << "U of BGR " << c.bgr;
        EXPECT_NEAR(y[3], c.v, 1) << "V of BGR " << c.bgr;
    }
}

TEST(ConvertBgrToYuyv, PairsShareTheMeanChroma) {
    cv::Mat img(1, 2, CV_8UC3);
    img.at<cv::Vec3b>(0, 0) = {0, 0, 255};  // red: Cr 240
    img.at<cv::Vec3b>(0, 1) = {255, 0, 0};  // blue: Cr 110
    const std::vector<std::uint8_t> y = toYuyv(img);
    EXPECT_NEAR(y[0], 81, 1) << "first pixel keeps its own luma";
    EXPECT_NEAR(y[2], 41, 1) << "second pixel keeps its own luma";
    EXPECT_NEAR(y[1], (90 + 240 + 1) / 2, 1) << "Cb is the pair's mean";
    EXPECT_NEAR(y[3], (240 + 110 + 1) / 2, 1) << "Cr is the pair's mean";
}

TEST(ConvertBgrToYuyv, RoundTripThroughTheCaptureDecoder) {
    // A smooth image (as camera frames mostly are): after YUYV and back the
    // mean error must stay below 1 grey level and no pixel may be off by
    // more than 6 (chroma subsampling and rounding).
    cv::Mat img(48, 64, CV_8UC3);
    for (int r = 0; r < img.rows; ++r) {
        for (int c = 0; c < img.cols; ++c) {
            img.at<cv::Vec3b>(r, c) = {static_cast<std::uint8_t>(40 + 2 * c),
                                       static_cast<std::uint8_t>(30 + 3 * r),
                                       static_cast<std::uint8_t>(200 - c - r)};
        }
    }
    const std::vector<std::uint8_t> yuyv = toYuyv(img);
    Result<cv::Mat> back = convertYuyv(yuyv, img.cols, img.rows, 0, OutputFormat::kBgr8);
    ASSERT_TRUE(back.ok()) << back.error().message;
    cv::Mat diff;
    cv::absdiff(img, *back, diff);
    const cv::Scalar mean = cv::mean(diff);
    double maxDiff = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &maxDiff);
    EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 1.0) << "mean abs difference after round trip";
    EXPECT_LE(maxDiff, 6.0) << "largest per-channel difference after round trip";
}

TEST(ConvertBgrToYuyv, HonoursTheRowStride) {
    const cv::Mat img(3, 4, CV_8UC3, cv::Scalar(0, 0, 0));
    const std::vector<std::uint8_t> y = toYuyv(img, 12);  // 8 bytes of pixels + 4 padding
    for (int r = 0; r < 3; ++r) {
        EXPECT_NEAR(y[r * 12], 16, 1) << "row " << r << " starts at its stride";
        for (int p = 8; p < 12; ++p) {
            EXPECT_EQ(y[r * 12 + p], 0xAB)
                << "padding byte " << p << " of row " << r << " must be left alone";
        }
    }
}

TEST(ConvertBgrToYuyv, RejectsBadInput) {
    std::vector<std::uint8_t> buf(64 * 64 * 2);
    EXPECT_FALSE(convertBgrToYuyv(cv::Mat(2, 3, CV_8UC3, cv::Scalar::all(0)), buf).ok())
        << "odd width";
    EXPECT_FALSE(convertBgrToYuyv(cv::Mat(2, 4, CV_8UC1, cv::Scalar::all(0)), buf).ok())
        << "grey image";
    std::vector<std::uint8_t> tiny(10);
    const Status s = convertBgrToYuyv(cv::Mat(2, 4, CV_8UC3, cv::Scalar::all(0)), tiny);
    ASSERT_FALSE(s.ok()) << "buffer of 10 bytes for 2x4";
    EXPECT_NE(s.error().message.find("too small"), std::string::npos) << s.error().message;
}

TEST(V4l2OutputWriter, MissingNodeIsNotFound) {
    V4l2OutputConfig c;
    c.device = "/dev/video-camploc-missing";
    Result<V4l2OutputWriter> w = V4l2OutputWriter::open(c);
    ASSERT_FALSE(w.ok());
    EXPECT_EQ(w.error().code, ErrorCode::kNotFound);
    EXPECT_NE(w.error().message.find("/dev/video-camploc-missing"), std::string::npos)
        << "the message names the device: " << w.error().message;
}

TEST(V4l2OutputWriter, NonV4l2NodeIsUnsupported) {
    V4l2OutputConfig c;
    c.device = "/dev/null";
    Result<V4l2OutputWriter> w = V4l2OutputWriter::open(c);
    ASSERT_FALSE(w.ok());
    EXPECT_EQ(w.error().code, ErrorCode::kUnsupported) << w.error().message;
}

TEST(V4l2OutputWriter, BadBufferCountIsInvalid) {
    V4l2OutputConfig c;
    c.device = "/dev/null";
    c.bufferCount = 1;
    Result<V4l2OutputWriter> w = V4l2OutputWriter::open(c);
    ASSERT_FALSE(w.ok());
    EXPECT_EQ(w.error().code, ErrorCode::kInvalidArgument) << w.error().message;
}

}  // namespace
}  // namespace camploc::hal
