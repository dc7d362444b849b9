#include "facelab/plates.h"

#include <OpenImageIO/imageio.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "facelab/error.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;
namespace {

constexpr int kWidth = 8, kHeight = 6;


// The 8-bit code of pixel (x, y), channel c of frame n in the fixtures: distinct per frame, pixel and channel.
int code(int n, int x, int y, int c) { return (n * 37 + x * 23 + y * 11 + c * 71) % 256; }
// A float fixture value, outside [0, 1] too: scene-linear EXR values are unbounded.
float value(int n, int x, int y, int c) { return (code(n, x, y, c) - 64) / 50.0f; }

// Writes one image with OpenImageIO itself, so that the reader is not tested against its own writer.
void write_fixture(const fs::path& path, int n, int width = kWidth, int height = kHeight) {
  const std::string ext = path.extension().string();
  const bool floating = ext == ".exr";
  OIIO::ImageSpec spec(width, height, 3, floating ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  if (ext == ".jpg") spec.attribute("CompressionQuality", 100);
  std::vector<float> f;
  std::vector<std::uint8_t> b;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) {
        f.push_back(value(n, x, y, c));
        b.push_back(static_cast<std::uint8_t>(code(n, x, y, c)));
      }
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out && out->open(path.string(), spec)) << OIIO::geterror();
  ASSERT_TRUE(floating ? out->write_image(OIIO::TypeDesc::FLOAT, f.data())
                       : out->write_image(OIIO::TypeDesc::UINT8, b.data()));
  out->close();
}

fs::path write_sequence(const fs::path& dir, const std::string& ext, int first, int last) {
  for (int n = first; n <= last; ++n) {
    char name[64];
    std::snprintf(name, sizeof name, "plate.%04d%s", n, ext.c_str());
    write_fixture(dir / name, n);
  }
  return dir / ("plate.%04d" + ext);
}

PlateSource source(const fs::path& path) {
  PlateSource s;
  s.path = path;
  return s;
}

}  // namespace

TEST(ImageSequence, ExrReadsBackExactlyAsLinear) {
  Plates plates(source(write_sequence(test::scratch_dir(), ".exr", 1, 2)));
  EXPECT_EQ(plates.colour_space(), ColourSpace::kLinear);
  const Image& image = plates.frame(2);
  ASSERT_EQ(image.width, kWidth);
  ASSERT_EQ(image.height, kHeight);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(image.pixel(x, y)[c], value(2, x, y, c)) << x << "," << y << "," << c;
}

TEST(ImageSequence, PrintfAndHashPatternsFindTheSameFrames) {
  const fs::path dir = test::scratch_dir();
  write_sequence(dir, ".exr", 3, 5);
  for (const char* pattern : {"plate.%04d.exr", "plate.####.exr"}) {
    const Plates plates(source(dir / pattern));
    EXPECT_EQ(plates.first_frame(), 3) << pattern;
    EXPECT_EQ(plates.last_frame(), 5) << pattern;
    EXPECT_EQ(plates.frame_count(), 3) << pattern;
    EXPECT_FALSE(plates.is_movie());
  }
}

TEST(ImageSequence, FilesWithOtherPaddingOrNamesAreNotFrames) {
  const fs::path dir = test::scratch_dir();
  write_sequence(dir, ".exr", 10, 11);
  write_fixture(dir / "plate.012.exr", 12);
  write_fixture(dir / "plate.0013.png", 13);
  write_fixture(dir / "other.0014.exr", 14);
  const Plates plates(source(dir / "plate.####.exr"));
  EXPECT_EQ(plates.first_frame(), 10);
  EXPECT_EQ(plates.last_frame(), 11);
}

TEST(ImageSequence, UnpaddedPatternReadsNumbersOfAnyLength) {
  const fs::path dir = test::scratch_dir();
  write_fixture(dir / "f9.exr", 9);
  write_fixture(dir / "f10.exr", 10);
  const Plates plates(source(dir / "f%d.exr"));
  EXPECT_EQ(plates.first_frame(), 9);
  EXPECT_EQ(plates.last_frame(), 10);
}

TEST(ImageSequence, PngDecodesFromSrgb) {
  Plates plates(source(write_sequence(test::scratch_dir(), ".png", 1, 1)));
  EXPECT_EQ(plates.colour_space(), ColourSpace::kSrgb);
  const Image& image = plates.frame(1);
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(image.pixel(x, y)[c], srgb_to_linear(code(1, x, y, c) / 255.0f), 1e-6f);
}

TEST(ImageSequence, PngCodeOf128ReadsAsItsSrgbDecodedValue) {
  const fs::path dir = test::scratch_dir();
  OIIO::ImageSpec spec(1, 1, 3, OIIO::TypeDesc::UINT8);
  const std::uint8_t grey[3] = {128, 128, 128};
  auto out = OIIO::ImageOutput::create((dir / "grey.0001.png").string());
  ASSERT_TRUE(out->open((dir / "grey.0001.png").string(), spec));
  out->write_image(OIIO::TypeDesc::UINT8, grey);
  out->close();
  Plates plates(source(dir / "grey.####.png"));
  EXPECT_FLOAT_EQ(plates.frame(1).pixel(0, 0)[0], srgb_to_linear(128.0f / 255.0f));
  EXPECT_NEAR(plates.frame(1).pixel(0, 0)[0], 0.2158605f, 1e-6f);
}

TEST(ImageSequence, GreyWithAlphaIsReplicatedToRgbAndAlphaDropped) {
  const fs::path path = test::scratch_dir() / "matte.png";
  OIIO::ImageSpec spec(1, 1, 2, OIIO::TypeDesc::UINT8);
  const std::uint8_t grey_alpha[2] = {128, 255};
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out->open(path.string(), spec));
  out->write_image(OIIO::TypeDesc::UINT8, grey_alpha);
  out->close();
  Plates plates(source(path));
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(plates.frame(1).pixel(0, 0)[c], srgb_to_linear(128.0f / 255.0f));
}

TEST(ImageSequence, ExplicitColourSpaceOverridesTheFileTypeDefault) {
  const fs::path dir = test::scratch_dir();
  PlateSource png = source(write_sequence(dir, ".png", 1, 1));
  png.colour_space = ColourSpace::kLinear;
  Plates linear_png(png);
  EXPECT_FLOAT_EQ(linear_png.frame(1).pixel(3, 2)[1], code(1, 3, 2, 1) / 255.0f);
  PlateSource exr = source(write_sequence(dir, ".exr", 1, 1));
  exr.colour_space = ColourSpace::kAcescg;
  float expected[3] = {value(1, 0, 0, 0), value(1, 0, 0, 1), value(1, 0, 0, 2)};
  to_working_space(ColourSpace::kAcescg, expected, 1);
  Plates acescg_exr(exr);
  const float* got = acescg_exr.frame(1).pixel(0, 0);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(got[c], expected[c]);
}

TEST(PlateSourceSetting, UnsetColourSpaceIsNamedAuto) {
  EXPECT_STREQ(to_string(std::optional<ColourSpace>()), "auto");
  EXPECT_STREQ(to_string(std::optional<ColourSpace>(ColourSpace::kAcescg)), "acescg");
}

TEST(ImageSequence, JpegReadsBackWithinCompressionTolerance) {
  const fs::path dir = test::scratch_dir();
  // A smooth ramp: JPEG at quality 100 keeps it within a few codes.
  OIIO::ImageSpec spec(16, 16, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("CompressionQuality", 100);
  std::vector<std::uint8_t> ramp;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c) ramp.push_back(static_cast<std::uint8_t>(60 + 4 * x + 2 * y + 20 * c));
  auto out = OIIO::ImageOutput::create((dir / "ramp.0001.jpg").string());
  ASSERT_TRUE(out->open((dir / "ramp.0001.jpg").string(), spec));
  out->write_image(OIIO::TypeDesc::UINT8, ramp.data());
  out->close();
  Plates plates(source(dir / "ramp.####.jpg"));
  const Image& image = plates.frame(1);
  for (std::size_t i = 0; i < ramp.size(); ++i)
    ASSERT_NEAR(linear_to_srgb(image.rgb[i]) * 255.0f, ramp[i], 3.0f) << i;
}

TEST(ImageSequence, FrameOfAnotherSizeIsAnErrorNamingThatFrame) {
  const fs::path dir = test::scratch_dir();
  write_sequence(dir, ".exr", 1, 3);
  write_fixture(dir / "plate.0002.exr", 2, kWidth, kHeight + 2);
  const Error e = test::capture_error([&] { Plates(source(dir / "plate.####.exr")); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.frame_number(), 2);
  EXPECT_EQ(e.file_path(), (dir / "plate.0002.exr").string());
}

TEST(ImageSequence, GapIsAnErrorNamingTheMissingFrame) {
  const fs::path dir = test::scratch_dir();
  write_sequence(dir, ".exr", 1, 4);
  fs::remove(dir / "plate.0003.exr");
  const Error e = test::capture_error([&] { Plates(source(dir / "plate.####.exr")); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.frame_number(), 3);
  EXPECT_EQ(e.file_path(), (dir / "plate.0003.exr").string());
}

TEST(ImageSequence, MissingFolderIsAnIoErrorNamingThePath) {
  const fs::path pattern = test::scratch_dir() / "absent" / "plate.####.exr";
  const Error e = test::capture_error([&] { Plates(source(pattern)); });
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(e.file_path(), pattern.string());
}

TEST(ImageSequence, PatternMatchingNothingIsAnIoError) {
  const fs::path pattern = test::scratch_dir() / "plate.####.exr";
  const Error e = test::capture_error([&] { Plates(source(pattern)); });
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(e.file_path(), pattern.string());
}

TEST(ImageSequence, FrameOutsideTheRangeIsAValidationErrorWithTheFrame) {
  const fs::path pattern = write_sequence(test::scratch_dir(), ".exr", 1, 2);
  Plates plates(source(pattern));
  const Error e = test::capture_error([&] { plates.frame(3); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.frame_number(), 3);
  EXPECT_EQ(e.file_path(), pattern.string());
}

TEST(StillImage, IsOneFrameNumberedFirstFrame) {
  const fs::path dir = test::scratch_dir();
  write_fixture(dir / "still.exr", 4);
  PlateSource s = source(dir / "still.exr");
  s.first_frame = 7;
  Plates plates(s);
  EXPECT_EQ(plates.first_frame(), 7);
  EXPECT_EQ(plates.last_frame(), 7);
  EXPECT_EQ(plates.frame(7).pixel(1, 1)[2], value(4, 1, 1, 2));
}

TEST(FrameCache, ReturnsTheSameDecodedFrame) {
  Plates plates(source(write_sequence(test::scratch_dir(), ".exr", 1, 3)));
  const Image* first = &plates.frame(2);
  EXPECT_EQ(&plates.frame(2), first);
}

TEST(FrameCache, KeepsTheMostRecentlyUsedFrames) {
  const fs::path dir = test::scratch_dir();
  PlateSource s = source(write_sequence(dir, ".exr", 1, 3));
  s.cache_frames = 2;
  Plates plates(s);
  plates.frame(1);
  plates.frame(2);
  plates.frame(1);
  plates.frame(3);  // evicts 2, the least recently used
  // With the files gone, only what the cache holds can still be read.
  for (int n = 1; n <= 3; ++n) fs::remove(write_sequence(dir, ".exr", n, n).parent_path() /
                                          ("plate.000" + std::to_string(n) + ".exr"));
  EXPECT_EQ(plates.frame(1).pixel(0, 0)[0], value(1, 0, 0, 0));
  EXPECT_EQ(plates.frame(3).pixel(0, 0)[0], value(3, 0, 0, 0));
  EXPECT_EQ(test::capture_error([&] { plates.frame(2); }).kind(), ErrorKind::kIo);
}

TEST(Srgb8, EightBitPlateComesBackAsItsOwnCodes) {
  Plates plates(source(write_sequence(test::scratch_dir(), ".png", 1, 1)));
  const std::vector<std::uint8_t> codes = plates.frame_srgb8(1);
  ASSERT_EQ(codes.size(), static_cast<std::size_t>(kWidth * kHeight * 3));
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(codes[(y * kWidth + x) * 3 + c], code(1, x, y, c));
}

TEST(WriteImage, ExrKeepsFloatLinearValues) {
  Image image;
  image.width = 3;
  image.height = 2;
  image.rgb = {0.1f, -0.5f, 7.25f, 1e-4f, 0.0f, 1.0f, 0.3f, 0.2f, 0.1f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 100.0f,
               0.5f, 0.25f, 0.125f};
  const fs::path path = test::scratch_dir() / "out" / "render.exr";
  write_image(path, image);
  EXPECT_EQ(Plates(source(path)).frame(1).rgb, image.rgb);
}

TEST(WriteImage, PngIsSrgbEncodedEightBit) {
  Image image;
  image.width = 2;
  image.height = 1;
  image.rgb = {0.2158605f, 0.0f, 1.0f, 0.5f, 0.05f, 0.9f};
  const fs::path path = test::scratch_dir() / "overlay.png";
  write_image(path, image);
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
  std::uint8_t codes[6];
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, codes);
  EXPECT_EQ(codes[0], 128);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(codes[i], std::lround(linear_to_srgb(image.rgb[i]) * 255.0f)) << i;
}

TEST(WriteImage, PixelCountThatDoesNotMatchTheSizeIsRefused) {
  Image image;
  image.width = 2;
  image.height = 2;
  image.rgb.assign(9, 0.0f);
  const fs::path path = test::scratch_dir() / "bad.exr";
  const Error e = test::capture_error([&] { write_image(path, image); });
  EXPECT_EQ(e.file_path(), path.string());
  EXPECT_FALSE(fs::exists(path));
}

// Flat frames of a known grey each: MPEG-4 keeps flat areas within a few codes of the original.
TEST(Movie, WrittenMp4ReadsBackItsFramesWithinTolerance) {
  const fs::path path = test::scratch_dir() / "grey.mp4";
  const int frames = 6;
  {
    cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 25.0,
                           cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened()) << "OpenCV cannot write mp4v";
    for (int n = 0; n < frames; ++n) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 + 30 * n, 100, 200 - 20 * n)));
  }
  PlateSource s = source(path);
  s.first_frame = 1001;
  Plates plates(s);
  EXPECT_TRUE(plates.is_movie());
  EXPECT_EQ(plates.width(), 64);
  EXPECT_EQ(plates.height(), 48);
  EXPECT_EQ(plates.first_frame(), 1001);
  EXPECT_EQ(plates.last_frame(), 1001 + frames - 1);
  for (int n = 0; n < frames; ++n) {
    const std::vector<std::uint8_t> rgb = plates.frame_srgb8(1001 + n);
    // OpenCV's scalar is BGR.
    EXPECT_NEAR(rgb[(24 * 64 + 32) * 3 + 0], 200 - 20 * n, 4) << n;
    EXPECT_NEAR(rgb[(24 * 64 + 32) * 3 + 1], 100, 4) << n;
    EXPECT_NEAR(rgb[(24 * 64 + 32) * 3 + 2], 40 + 30 * n, 4) << n;
  }
}

TEST(Movie, CarphoneHas120FramesOf176By144) {
  Plates plates(source(test::shared_path("plates/carphone/carphone.mp4")));
  EXPECT_EQ(plates.first_frame(), 1);
  EXPECT_EQ(plates.last_frame(), 120);
  EXPECT_EQ(plates.width(), 176);
  EXPECT_EQ(plates.height(), 144);
  EXPECT_EQ(plates.frame(120).width, 176);
}

TEST(Movie, BackwardJumpReturnsTheSamePixelsAsTheFirstRead) {
  PlateSource s = source(test::shared_path("plates/carphone/carphone.mp4"));
  s.cache_frames = 1;
  Plates plates(s);
  const std::vector<float> first_read = plates.frame(10).rgb;
  const std::vector<float> next = plates.frame(11).rgb;
  plates.frame(90);
  EXPECT_EQ(plates.frame(10).rgb, first_read);
  EXPECT_NE(first_read, next);
}

TEST(Movie, MissingFileIsAnIoErrorNamingThePath) {
  const fs::path path = test::scratch_dir() / "absent.mp4";
  const Error e = test::capture_error([&] { Plates(source(path)); });
  EXPECT_EQ(e.kind(), ErrorKind::kIo);
  EXPECT_EQ(e.file_path(), path.string());
}

TEST(Movie, FrameOutsideTheRangeNamesTheFrame) {
  Plates plates(source(test::shared_path("plates/carphone/carphone.mp4")));
  const Error e = test::capture_error([&] { plates.frame(121); });
  EXPECT_EQ(e.kind(), ErrorKind::kValidation);
  EXPECT_EQ(e.frame_number(), 121);
}

}  // namespace facelab
