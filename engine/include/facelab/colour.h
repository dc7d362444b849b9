// Colour conversions between a plate's encoding and FaceLab's working space, scene-linear Rec.709
// (DESIGN.md §8 `colorspace`), and back to display sRGB for landmark plugins and review images.
#pragma once

#include <string>

namespace facelab {

enum class ColourSpace {
  kSrgb,     // display sRGB (IEC 61966-2-1 piecewise curve)
  kRec709,   // Rec.709 OETF-encoded video (inverse OETF to linear)
  kLinear,   // linear Rec.709 primaries: no conversion
  kAcescg,   // ACEScg (AP1) linear: primaries converted to Rec.709 with the Bradford-adapted matrix
};

// "srgb", "rec709", "linear", "acescg"; anything else is Error(kFormat) (an OCIO name needs $OCIO, which
// this build does not support yet, and the error says so).
ColourSpace parse_colour_space(const std::string& name);
const char* to_string(ColourSpace space);

float srgb_to_linear(float encoded);
float linear_to_srgb(float linear);
float rec709_to_linear(float encoded);

// Converts interleaved RGB in place from `space` to linear Rec.709.
void to_working_space(ColourSpace space, float* rgb, long pixel_count);

}  // namespace facelab
