#include "facelab/colour.h"

#include <cmath>
#include <cstdlib>

#include "facelab/error.h"

namespace facelab {
namespace {

// ACEScg (AP1, D60) to linear Rec.709 (D65) with Bradford chromatic adaptation, as in the ACES 1.x
// OpenColorIO configs; each row sums to 1 so that ACEScg white stays white.
constexpr float kAcescgToRec709[3][3] = {
    {1.70505099f, -0.62179212f, -0.08325887f},
    {-0.13025642f, 1.14080474f, -0.01054832f},
    {-0.02400336f, -0.12896898f, 1.15297233f},
};

}  // namespace

ColourSpace parse_colour_space(const std::string& name) {
  if (name == "srgb") return ColourSpace::kSrgb;
  if (name == "rec709") return ColourSpace::kRec709;
  if (name == "linear") return ColourSpace::kLinear;
  if (name == "acescg") return ColourSpace::kAcescg;
  const char* ocio = std::getenv("OCIO");
  std::string message = "unknown colour space '" + name + "': expected srgb, rec709, linear or acescg";
  message += ocio && *ocio ? "; $OCIO is set, but OpenColorIO colour spaces are not supported in this build"
                           : "; OpenColorIO colour-space names are not supported in this build";
  throw Error(ErrorKind::kFormat, message);
}

const char* to_string(ColourSpace space) {
  switch (space) {
    case ColourSpace::kSrgb: return "srgb";
    case ColourSpace::kRec709: return "rec709";
    case ColourSpace::kLinear: return "linear";
    case ColourSpace::kAcescg: return "acescg";
  }
  return "unknown";
}

float srgb_to_linear(float encoded) {
  return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

float linear_to_srgb(float linear) {
  return linear <= 0.0031308f ? linear * 12.92f : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

float rec709_to_linear(float encoded) {
  // Inverse of the BT.709 OETF V = α·L^0.45 − (α − 1) for L ≥ β, V = 4.5·L below, with the exact α and β
  // (not the rounded 1.099 and 0.018, whose two pieces do not meet).
  constexpr float kAlpha = 1.09929682680944f;
  constexpr float kBeta = 0.018053968510807f;
  return encoded < 4.5f * kBeta ? encoded / 4.5f : std::pow((encoded + kAlpha - 1.0f) / kAlpha, 1.0f / 0.45f);
}

void to_working_space(ColourSpace space, float* rgb, long pixel_count) {
  const long n = pixel_count * 3;
  switch (space) {
    case ColourSpace::kLinear:
      return;
    case ColourSpace::kSrgb:
      for (long i = 0; i < n; ++i) rgb[i] = srgb_to_linear(rgb[i]);
      return;
    case ColourSpace::kRec709:
      for (long i = 0; i < n; ++i) rgb[i] = rec709_to_linear(rgb[i]);
      return;
    case ColourSpace::kAcescg:
      for (long i = 0; i < n; i += 3) {
        const float in[3] = {rgb[i], rgb[i + 1], rgb[i + 2]};
        for (int row = 0; row < 3; ++row)
          rgb[i + row] = kAcescgToRec709[row][0] * in[0] + kAcescgToRec709[row][1] * in[1] +
                         kAcescgToRec709[row][2] * in[2];
      }
      return;
  }
}

}  // namespace facelab
