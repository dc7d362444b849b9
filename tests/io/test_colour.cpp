#include "facelab/colour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "facelab/error.h"

namespace facelab {

TEST(Srgb, HalfDecodesToTheKnownLinearValue) { EXPECT_NEAR(srgb_to_linear(0.5f), 0.214041f, 1e-6f); }

TEST(Srgb, LinearSegmentEndsAtTheBoundary) {
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.04045f / 12.92f, 1e-9f);
  EXPECT_NEAR(srgb_to_linear(0.04045f), 0.0031308f, 1e-7f);
  // The two pieces meet: no jump across the boundary.
  EXPECT_NEAR(srgb_to_linear(0.04046f), srgb_to_linear(0.04045f), 1e-6f);
  EXPECT_NEAR(linear_to_srgb(0.0031308f), 0.04045f, 1e-6f);
}

TEST(Srgb, EveryEightBitCodeRoundTrips) {
  for (int code = 0; code < 256; ++code) {
    const float encoded = code / 255.0f;
    EXPECT_EQ(std::lround(linear_to_srgb(srgb_to_linear(encoded)) * 255.0f), code);
  }
}

TEST(Srgb, EndpointsAreFixed) {
  EXPECT_EQ(srgb_to_linear(0.0f), 0.0f);
  EXPECT_NEAR(srgb_to_linear(1.0f), 1.0f, 1e-6f);
}

TEST(Rec709, HalfDecodesThroughTheInverseOetf) { EXPECT_NEAR(rec709_to_linear(0.5f), 0.259719f, 1e-6f); }

TEST(Rec709, LinearSegmentEndsAtTheBoundary) {
  EXPECT_NEAR(rec709_to_linear(0.0812428f), 0.0180540f, 1e-7f);
  // The two pieces meet: no jump across the boundary.
  EXPECT_NEAR(rec709_to_linear(0.0812429f), rec709_to_linear(0.0812428f), 1e-7f);
}

TEST(Acescg, WhiteStaysWhite) {
  float rgb[3] = {1.0f, 1.0f, 1.0f};
  to_working_space(ColourSpace::kAcescg, rgb, 1);
  for (float c : rgb) EXPECT_NEAR(c, 1.0f, 1e-6f);
}

TEST(Acescg, PrimariesMapToTheAcesConfigMatrixColumns) {
  // Columns of the ACES 1.x OCIO config's "ACEScg to Linear Rec.709" matrix (Bradford).
  const float expected[3][3] = {{1.7050510f, -0.1302564f, -0.0240034f},
                                {-0.6217921f, 1.1408047f, -0.1289690f},
                                {-0.0832589f, -0.0105483f, 1.1529723f}};
  for (int primary = 0; primary < 3; ++primary) {
    float rgb[3] = {0.0f, 0.0f, 0.0f};
    rgb[primary] = 1.0f;
    to_working_space(ColourSpace::kAcescg, rgb, 1);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(rgb[c], expected[primary][c], 1e-6f) << primary << "," << c;
  }
}

TEST(WorkingSpace, SrgbBufferIsDecodedPerChannel) {
  float rgb[6] = {0.5f, 0.0f, 1.0f, 0.04045f, 0.25f, 0.75f};
  to_working_space(ColourSpace::kSrgb, rgb, 2);
  const float in[6] = {0.5f, 0.0f, 1.0f, 0.04045f, 0.25f, 0.75f};
  for (int i = 0; i < 6; ++i) EXPECT_EQ(rgb[i], srgb_to_linear(in[i]));
}

TEST(WorkingSpace, LinearIsLeftAlone) {
  float rgb[3] = {0.5f, -0.25f, 7.0f};
  to_working_space(ColourSpace::kLinear, rgb, 1);
  EXPECT_EQ(rgb[0], 0.5f);
  EXPECT_EQ(rgb[1], -0.25f);
  EXPECT_EQ(rgb[2], 7.0f);
}

TEST(ColourSpaceName, KnownNamesRoundTrip) {
  for (ColourSpace s : {ColourSpace::kSrgb, ColourSpace::kRec709, ColourSpace::kLinear, ColourSpace::kAcescg})
    EXPECT_EQ(parse_colour_space(to_string(s)), s);
}

TEST(ColourSpaceName, UnknownNameIsAFormatErrorThatMentionsOcio) {
  try {
    parse_colour_space("ACES - ACEScct");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kFormat);
    EXPECT_NE(e.message().find("ACES - ACEScct"), std::string::npos);
    EXPECT_NE(e.message().find("OpenColorIO"), std::string::npos);
    EXPECT_NE(e.message().find("not supported in this build"), std::string::npos);
  }
}

TEST(ColourSpaceName, OcioNameWithOcioSetStillSaysItIsNotSupported) {
  ::setenv("OCIO", "/studio/config.ocio", 1);
  try {
    parse_colour_space("Utility - Linear - sRGB");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kFormat);
    EXPECT_NE(e.message().find("$OCIO is set"), std::string::npos);
  }
  ::unsetenv("OCIO");
}

}  // namespace facelab
