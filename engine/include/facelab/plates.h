// Plates: the frames of a shot as scene-linear float RGB, read from image sequences (OpenImageIO: EXR,
// PNG, JPEG, TIFF, DPX, ...) or movie files (OpenCV: .mp4, .mov), with a small LRU cache of decoded frames.
#pragma once

#include <cstdint>
#include <filesystem>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "facelab/colour.h"

namespace facelab {

// An RGB float image, top row first, interleaved: rgb[(y·width + x)·3 + c].
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;
  float* pixel(int x, int y) { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
  const float* pixel(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

struct PlateSource {
  // A movie file, or an image sequence pattern: "plate.%04d.exr" (printf) or "plate.####.exr" (one # per
  // digit). Relative paths are resolved by the caller (the shot reader resolves them against shot.json).
  std::filesystem::path path;
  int first_frame = 1;                       // plate frame number of a movie's first frame
  ColourSpace colour_space = ColourSpace::kSrgb;
  std::size_t cache_frames = 8;              // decoded frames kept in the LRU cache
};

class Plates {
 public:
  // Opens the source and finds its frame range (a sequence: the files that exist; a movie: first_frame
  // onwards, one per decoded frame) and resolution. Throws Error(kIo) naming the path when nothing is there.
  explicit Plates(PlateSource source);
  ~Plates();
  Plates(Plates&&) noexcept;
  Plates& operator=(Plates&&) noexcept;

  int width() const;
  int height() const;
  int first_frame() const;  // inclusive range of plate frame numbers
  int last_frame() const;
  int frame_count() const { return last_frame() - first_frame() + 1; }
  bool is_movie() const;
  const PlateSource& source() const;

  // Frame `frame` (plate numbering) in linear Rec.709. Movies decode sequentially (seeking in H.264 drifts),
  // so a backward jump reopens the file. Throws Error(kIo / kValidation) with .frame(frame) on failure or
  // when `frame` is outside the range.
  const Image& frame(int frame);

  // The same frame as 8-bit display sRGB, top row first, interleaved RGB (what landmark plugins get).
  std::vector<std::uint8_t> frame_srgb8(int frame);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Writes `image` (linear) to `path` through OpenImageIO: float EXR as is, 8-bit formats sRGB-encoded.
void write_image(const std::filesystem::path& path, const Image& image);

}  // namespace facelab
