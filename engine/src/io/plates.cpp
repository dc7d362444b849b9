#include "facelab/plates.h"

#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>
#include <unordered_map>

#include "facelab/error.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_movie_file(const fs::path& path) {
  static const char* const kMovieExtensions[] = {".mp4", ".mov", ".m4v", ".avi", ".mkv",
                                                  ".webm", ".mxf", ".mpg", ".mpeg"};
  const std::string ext = lower_extension(path);
  return std::any_of(std::begin(kMovieExtensions), std::end(kMovieExtensions),
                     [&](const char* e) { return ext == e; });
}

// The frame-number part of a sequence's file name: "plate.%04d.exr" or "plate.####.exr" → prefix "plate.",
// padding 4, suffix ".exr". Padding 0 ("%d") means no leading zeros.
struct SequencePattern {
  fs::path folder;
  std::string prefix, suffix;
  int padding = 0;

  std::string file_name(int frame) const {
    std::string digits = std::to_string(frame);
    if (static_cast<int>(digits.size()) < padding) digits.insert(0, padding - digits.size(), '0');
    return prefix + digits + suffix;
  }
  fs::path path(int frame) const { return folder / file_name(frame); }

  // The frame number of `name`, when it is exactly what file_name() gives for that number.
  std::optional<int> match(const std::string& name) const {
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      return std::nullopt;
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return std::nullopt;
    const int frame = std::stoi(digits);
    if (file_name(frame) != name) return std::nullopt;
    return frame;
  }
};

std::optional<SequencePattern> parse_pattern(const fs::path& path) {
  const std::string name = path.filename().string();
  SequencePattern p;
  p.folder = path.parent_path();
  if (const auto hash = name.find('#'); hash != std::string::npos) {
    const auto end = name.find_first_not_of('#', hash);
    p.prefix = name.substr(0, hash);
    p.suffix = end == std::string::npos ? "" : name.substr(end);
    p.padding = static_cast<int>((end == std::string::npos ? name.size() : end) - hash);
    return p;
  }
  if (const auto percent = name.find('%'); percent != std::string::npos) {
    std::size_t i = percent + 1;
    while (i < name.size() && std::isdigit(static_cast<unsigned char>(name[i]))) ++i;
    if (i >= name.size() || name[i] != 'd')
      throw Error(ErrorKind::kUsage, "unsupported sequence pattern: expected %d, %0Nd or ####")
          .file(path.string());
    const std::string width = name.substr(percent + 1, i - percent - 1);
    if (!width.empty() && width[0] != '0')
      throw Error(ErrorKind::kUsage, "unsupported sequence pattern %" + width +
                                         "d: frame numbers are padded with zeros (%0Nd)")
          .file(path.string());
    p.prefix = name.substr(0, percent);
    p.suffix = name.substr(i + 1);
    p.padding = width.empty() ? 0 : std::stoi(width);
    return p;
  }
  return std::nullopt;
}

struct ImageHeader {
  int width = 0, height = 0;
  bool floating_point = false;
};

std::unique_ptr<OIIO::ImageInput> open_image(const fs::path& path, int frame) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in)
    throw Error(ErrorKind::kIo, "cannot read image: " + OIIO::geterror()).file(path.string()).frame(frame);
  return in;
}

ImageHeader header_of(const OIIO::ImageSpec& spec) {
  return {spec.full_width, spec.full_height, spec.format.is_floating_point()};
}

// Reads RGB as float: grey (with or without alpha) is replicated, alpha and other channels dropped; a data window smaller than the
// display window (EXR) lands at its offset, zero outside.
Image read_image_file(const fs::path& path, int frame) {
  auto in = open_image(path, frame);
  const OIIO::ImageSpec& spec = in->spec();
  const int channels = spec.nchannels >= 3 ? 3 : 1;
  std::vector<float> data(static_cast<std::size_t>(spec.width) * spec.height * channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data()))
    throw Error(ErrorKind::kIo, "cannot decode image: " + in->geterror()).file(path.string()).frame(frame);
  Image image;
  image.width = spec.full_width;
  image.height = spec.full_height;
  image.rgb.assign(static_cast<std::size_t>(image.width) * image.height * 3, 0.0f);
  for (int y = 0; y < spec.height; ++y) {
    const int ty = y + spec.y - spec.full_y;
    if (ty < 0 || ty >= image.height) continue;
    for (int x = 0; x < spec.width; ++x) {
      const int tx = x + spec.x - spec.full_x;
      if (tx < 0 || tx >= image.width) continue;
      const float* src = &data[(static_cast<std::size_t>(y) * spec.width + x) * channels];
      float* dst = image.pixel(tx, ty);
      for (int c = 0; c < 3; ++c) dst[c] = src[std::min(c, channels - 1)];
    }
  }
  return image;
}

Image from_bgr8(const cv::Mat& bgr) {
  Image image;
  image.width = bgr.cols;
  image.height = bgr.rows;
  image.rgb.resize(static_cast<std::size_t>(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* row = bgr.ptr<std::uint8_t>(y);
    float* dst = image.pixel(0, y);
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) dst[x * 3 + c] = row[x * 3 + (2 - c)] / 255.0f;
  }
  return image;
}

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

}  // namespace

const char* to_string(const std::optional<ColourSpace>& space) { return space ? to_string(*space) : "auto"; }

struct Plates::State {
  struct CachedFrame {
    int frame;
    Image image;
  };

  PlateSource source;
  int width = 0, height = 0;
  int first = 0, last = -1;
  ColourSpace colour_space = ColourSpace::kSrgb;

  // Sequences and stills: one file per frame, first..last.
  std::vector<fs::path> files;

  // Movies: the capture and the 0-based index of the frame its next read() returns.
  bool movie = false;
  cv::VideoCapture capture;
  int next_index = 0;

  // Most recently used first.
  std::list<CachedFrame> lru;
  std::unordered_map<int, std::list<CachedFrame>::iterator> cached;

  void open_sequence(const SequencePattern& pattern);
  void open_still();
  void open_movie();
  void check_size(const Image& image, int frame, const fs::path& file) const;
  Image decode(int frame);
  Image decode_movie(int frame);
  void remember(int frame, Image image);
};

void Plates::State::open_sequence(const SequencePattern& pattern) {
  const std::string where = source.path.string();
  const fs::path folder = pattern.folder.empty() ? fs::path(".") : pattern.folder;
  std::error_code ec;
  if (!fs::is_directory(folder, ec))
    throw Error(ErrorKind::kIo, "the sequence's folder does not exist: " + folder.string()).file(where);
  std::map<int, fs::path> found;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (const auto frame = pattern.match(entry.path().filename().string())) found[*frame] = entry.path();
  if (ec) throw Error(ErrorKind::kIo, "cannot list the sequence's folder: " + ec.message()).file(where);
  if (found.empty()) throw Error(ErrorKind::kIo, "no files match the sequence pattern").file(where);

  first = found.begin()->first;
  last = found.rbegin()->first;
  for (int frame = first; frame <= last; ++frame) {
    const auto it = found.find(frame);
    if (it == found.end())
      throw Error(ErrorKind::kValidation, "frame is missing from the sequence " + where)
          .file(pattern.path(frame).string())
          .frame(frame);
    files.push_back(it->second);
  }

  // Every header now, so that a bad frame fails the job at setup rather than hours into a solve.
  for (int frame = first; frame <= last; ++frame) {
    const fs::path& file = files[frame - first];
    const ImageHeader h = header_of(open_image(file, frame)->spec());
    if (frame == first) {
      width = h.width;
      height = h.height;
      colour_space = source.colour_space.value_or(h.floating_point ? ColourSpace::kLinear : ColourSpace::kSrgb);
    } else if (h.width != width || h.height != height) {
      throw Error(ErrorKind::kValidation, "is " + size_text(h.width, h.height) + " but frame " +
                                              std::to_string(first) + " is " + size_text(width, height))
          .file(file.string())
          .frame(frame);
    }
  }
}

void Plates::State::open_still() {
  if (!fs::is_regular_file(source.path))
    throw Error(ErrorKind::kIo, "no such image file").file(source.path.string());
  first = last = source.first_frame;
  files.push_back(source.path);
  const ImageHeader h = header_of(open_image(source.path, first)->spec());
  width = h.width;
  height = h.height;
  colour_space = source.colour_space.value_or(h.floating_point ? ColourSpace::kLinear : ColourSpace::kSrgb);
}

void Plates::State::open_movie() {
  const std::string where = source.path.string();
  if (!fs::is_regular_file(source.path)) throw Error(ErrorKind::kIo, "no such movie file").file(where);
  movie = true;
  colour_space = source.colour_space.value_or(ColourSpace::kSrgb);
  // The container's frame count is an estimate for many files (and H.264 seeking drifts), so the frames
  // are counted by decoding the movie once; grab() skips the colour conversion.
  cv::VideoCapture counter(where, cv::CAP_FFMPEG);
  cv::Mat bgr;
  if (!counter.isOpened() || !counter.read(bgr) || bgr.empty())
    throw Error(ErrorKind::kIo, "cannot decode the movie").file(where);
  int count = 1;
  while (counter.grab()) ++count;
  first = source.first_frame;
  last = first + count - 1;
  width = bgr.cols;
  height = bgr.rows;
  Image image = from_bgr8(bgr);
  to_working_space(colour_space, image.rgb.data(), static_cast<long>(image.width) * image.height);
  remember(first, std::move(image));
}

void Plates::State::check_size(const Image& image, int frame, const fs::path& file) const {
  if (image.width != width || image.height != height)
    throw Error(ErrorKind::kValidation, "is " + size_text(image.width, image.height) + " but frame " +
                                            std::to_string(first) + " is " + size_text(width, height))
        .file(file.string())
        .frame(frame);
}

Image Plates::State::decode_movie(int frame) {
  const std::string where = source.path.string();
  const int index = frame - first;
  if (!capture.isOpened() || index < next_index) {
    capture.release();
    if (!capture.open(where, cv::CAP_FFMPEG))
      throw Error(ErrorKind::kIo, "cannot reopen the movie").file(where).frame(frame);
    next_index = 0;
  }
  for (; next_index < index; ++next_index)
    if (!capture.grab())
      throw Error(ErrorKind::kIo, "the movie ended early").file(where).frame(first + next_index);
  cv::Mat bgr;
  if (!capture.read(bgr) || bgr.empty()) {
    capture.release();
    throw Error(ErrorKind::kIo, "cannot decode the frame").file(where).frame(frame);
  }
  ++next_index;
  Image image = from_bgr8(bgr);
  check_size(image, frame, source.path);
  return image;
}

Image Plates::State::decode(int frame) {
  Image image;
  if (movie) {
    image = decode_movie(frame);
  } else {
    const fs::path& file = files[frame - first];
    image = read_image_file(file, frame);
    check_size(image, frame, file);
  }
  to_working_space(colour_space, image.rgb.data(), static_cast<long>(image.width) * image.height);
  return image;
}

void Plates::State::remember(int frame, Image image) {
  lru.push_front({frame, std::move(image)});
  cached[frame] = lru.begin();
  while (lru.size() > std::max<std::size_t>(source.cache_frames, 1)) {
    cached.erase(lru.back().frame);
    lru.pop_back();
  }
}

Plates::Plates(PlateSource source) : state_(std::make_unique<State>()) {
  state_->source = std::move(source);
  if (const auto pattern = parse_pattern(state_->source.path))
    state_->open_sequence(*pattern);
  else if (is_movie_file(state_->source.path))
    state_->open_movie();
  else
    state_->open_still();
}

Plates::~Plates() = default;
Plates::Plates(Plates&&) noexcept = default;
Plates& Plates::operator=(Plates&&) noexcept = default;

int Plates::width() const { return state_->width; }
int Plates::height() const { return state_->height; }
int Plates::first_frame() const { return state_->first; }
int Plates::last_frame() const { return state_->last; }
bool Plates::is_movie() const { return state_->movie; }
const PlateSource& Plates::source() const { return state_->source; }
ColourSpace Plates::colour_space() const { return state_->colour_space; }

const Image& Plates::frame(int frame) {
  State& s = *state_;
  if (frame < s.first || frame > s.last)
    throw Error(ErrorKind::kValidation, "outside the plate's frames " + std::to_string(s.first) + "-" +
                                            std::to_string(s.last))
        .file(s.source.path.string())
        .frame(frame);
  if (const auto it = s.cached.find(frame); it != s.cached.end()) {
    s.lru.splice(s.lru.begin(), s.lru, it->second);
    return it->second->image;
  }
  s.remember(frame, s.decode(frame));
  return s.lru.front().image;
}

std::vector<std::uint8_t> Plates::frame_srgb8(int frame) {
  const Image& image = this->frame(frame);
  std::vector<std::uint8_t> out(image.rgb.size());
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = static_cast<std::uint8_t>(
        std::lround(std::clamp(linear_to_srgb(image.rgb[i]), 0.0f, 1.0f) * 255.0f));
  return out;
}

void write_image(const fs::path& path, const Image& image) {
  const std::string where = path.string();
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw Error(ErrorKind::kUsage, "image of " + size_text(image.width, image.height) + " holds " +
                                       std::to_string(image.rgb.size()) + " values, expected width·height·3")
        .file(where);
  const bool linear_float = lower_extension(path) == ".exr";
  auto out = OIIO::ImageOutput::create(where);
  if (!out) throw Error(ErrorKind::kIo, "no image writer for this file type: " + OIIO::geterror()).file(where);

  OIIO::ImageSpec spec(image.width, image.height, 3, linear_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", linear_float ? "Linear" : "sRGB");
  std::vector<std::uint8_t> encoded;
  if (!linear_float) {
    encoded.resize(image.rgb.size());
    for (std::size_t i = 0; i < encoded.size(); ++i)
      encoded[i] = static_cast<std::uint8_t>(
          std::lround(std::clamp(linear_to_srgb(image.rgb[i]), 0.0f, 1.0f) * 255.0f));
  }

  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  static std::atomic<int> counter{0};
  // The writer was chosen from `path`'s extension, so the temp file's name need not keep it.
  const fs::path temp = where + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const bool written =
      out->open(temp.string(), spec) &&
      (linear_float ? out->write_image(OIIO::TypeDesc::FLOAT, image.rgb.data())
                    : out->write_image(OIIO::TypeDesc::UINT8, encoded.data())) &&
      out->close();
  if (!written) {
    const std::string why = out->geterror();
    fs::remove(temp, ec);
    throw Error(ErrorKind::kIo, "cannot write image: " + why).file(where);
  }
  fs::rename(temp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(temp, ec);
    throw Error(ErrorKind::kIo, "cannot rename the written image into place: " + why).file(where);
  }
}

}  // namespace facelab
