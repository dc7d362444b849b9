// Review renders of a solution (DESIGN.md §8 "Review renders"): per frame and actor, the plate with the
// fitted mesh overlaid — shaded and wireframe variants, iBUG-68 landmarks drawn — as 8-bit sRGB images for
// dailies, and a multi-layer EXR (render, depth, triangle id, mask, residual) for compositing.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "facelab/compute.h"
#include "facelab/plates.h"
#include "facelab/shading.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "facelab/visibility_buffer.h"

namespace facelab {

enum class ReviewImageFormat { kPng, kJpeg };

struct ReviewOptions {
  std::filesystem::path out;                 // created
  std::optional<std::array<int, 2>> frames;  // inclusive plate frame numbers; default: the shot's range
  ReviewImageFormat format = ReviewImageFormat::kPng;
  float shaded_opacity = 0.7f;               // of the shaded render over the plate
};

struct ReviewSummary {
  int rendered = 0;  // (frame, actor) pairs written
  int skipped = 0;   // pairs the solution has no ok frame for
  std::vector<std::filesystem::path> files;
};

// Writes, for each frame of the range and each actor of `solution` with an ok frame there, into
// options.out: <actor>.shaded.####.png (the shaded render blended over the plate), <actor>.wire.####.png
// (the edges of the triangles the visibility buffer shows), both with the rig's ibug68 landmarks (filled
// where the camera sees them, hollow where the head hides them), and <actor>.####.exr (write_review_exr).
// Each actor renders with its solution's rig (resolved against `solution_file`), identity, albedo (grey 0.5
// when it has none), per-frame or shared light (review_light() when it has none) and per-frame or shared key
// light with its cast shadows (none when it has neither). Errors: a frame range
// outside the shot or an expression the rig lacks is Error(kUsage / kValidation) naming the file and key.
ReviewSummary render_review(compute::Context& context, const Shot& shot, const Solution& solution,
                            const std::filesystem::path& solution_file, const ReviewOptions& options);

// The light for solutions that have none (landmark-only fits): a key light from just above the camera and
// an ambient term, so the shape reads clearly.
ShLight review_light();

// One actor's EXR layers over the rendered region (display window: the plate; data window: the region).
struct ReviewLayers {
  int plate_width = 0, plate_height = 0;
  PixelRegion region;
  std::vector<float> rgb;              // R, G, B: the render, 0 where empty
  std::vector<float> mask;             // A and mask.Y: 1 where a triangle covers the pixel centre
  std::vector<float> depth;            // depth.Z: camera-space z, 0 where empty
  std::vector<std::uint32_t> triangle; // triangle.id: triangle index + 1, 0 where empty
  std::vector<float> residual;         // residual.R/G/B: plate − render where covered, 0 elsewhere
};

// From a render's visibility buffer and shading (same region) and the linear plate.
ReviewLayers review_layers(const VisibilityBuffer& visibility, const ShadedImage& shaded, const Image& plate);

// Channels R, G, B, A, depth.Z, mask.Y, residual.R, residual.G, residual.B as FLOAT and triangle.id as UINT;
// atomically. An empty region is Error(kUsage) (an EXR data window cannot be empty).
void write_review_exr(const std::filesystem::path& path, const ReviewLayers& layers);

}  // namespace facelab
