// Plates: the frames of a shot as scene-linear float RGB, read from image sequences (OpenImageIO: EXR,
// PNG, JPEG, TIFF, DPX, ...) or movie files (OpenCV: .mp4, .mov), with a small LRU cache of decoded frames.
#pragma once

#include <cstdint>
#include <filesystem>
#include <list>
#include <memory>
#include <optional>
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
  // A movie file (.mp4, .mov, .avi, .mkv, ...), an image sequence pattern: "plate.%04d.exr" (printf) or
  // "plate.####.exr" (one # per digit), or a single still image (one frame, numbered first_frame).
  // Relative paths are resolved by the caller (the shot reader resolves them against shot.json).
  std::filesystem::path path;
  int first_frame = 1;                       // plate frame number of a movie's (or a still's) first frame
  // The encoding of the pixel values. Unset: 8/16-bit files and movies are display-referred sRGB, float
  // files (EXR) are already linear Rec.709. When set, it applies to every file whatever its pixel type.
  std::optional<ColourSpace> colour_space;
  std::size_t cache_frames = 8;              // decoded frames kept in the LRU cache (at least 1)
};

// A source's colour-space setting by name: the colour space's name, or "auto" (by file type) when unset.
const char* to_string(const std::optional<ColourSpace>& space);

class Plates {
 public:
  // Opens the source and finds its frame range (a sequence: the files in its folder that match the pattern,
  // which must have no gaps and one resolution; a movie: first_frame onwards, one per frame, counted by
  // decoding it once) and resolution. Throws Error(kIo) naming the path when nothing is there, and
  // Error(kValidation) naming the frame and file for a gap or a frame of another size.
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
  // The encoding its pixels are decoded from: the source's colour space, else the default for its files.
  ColourSpace colour_space() const;

  // Frame `frame` (plate numbering) in linear Rec.709. Movies decode sequentially (seeking in H.264 drifts),
  // so a backward jump reopens the file. Throws Error(kIo / kValidation) with .frame(frame) on failure or
  // when `frame` is outside the range. The reference stays valid until `cache_frames` other frames have been
  // read. Not thread-safe: one thread reads a Plates at a time.
  const Image& frame(int frame);

  // The same frame as 8-bit display sRGB, top row first, interleaved RGB (what landmark plugins get).
  std::vector<std::uint8_t> frame_srgb8(int frame);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Writes `image` (linear) to `path` through OpenImageIO, atomically (temp file + rename), creating missing
// folders: .exr as float32 linear, every other format 8-bit sRGB-encoded. Throws Error(kIo) naming the path.
void write_image(const std::filesystem::path& path, const Image& image);

}  // namespace facelab
