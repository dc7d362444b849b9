#include "facelab/synth.h"

#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>
#include <optional>
#include <cmath>
#include <cstdio>
#include <random>
#include <system_error>

#include "facelab/error.h"
#include "facelab/log.h"
#include "facelab/performance.h"
#include "facelab/rig_eval.h"
#include "facelab/rig_render.h"
#include "facelab/shot.h"
#include "facelab/solution.h"
#include "random_streams.h"
#include "shared/sh.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Point2 {
  double x, y;
};

double segment_distance(Point2 p, Point2 a, Point2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length2 = dx * dx + dy * dy;
  const double s = length2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / length2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - s * dx, p.y - a.y - s * dy);
}

// Signed distance to a closed polygon: negative inside (even-odd rule).
double polygon_distance(Point2 p, const std::vector<Point2>& polygon) {
  double distance = 1e30;
  bool inside = false;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    const Point2 a = polygon[i], b = polygon[j];
    distance = std::min(distance, segment_distance(p, a, b));
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside ? -distance : distance;
}

double polyline_distance(Point2 p, const std::vector<Point2>& line) {
  double distance = 1e30;
  for (std::size_t i = 1; i < line.size(); ++i) distance = std::min(distance, segment_distance(p, line[i - 1], line[i]));
  return distance;
}

const RigRegion* find_region(const Rig& rig, const char* name) {
  const auto it = rig.regions.find(name);
  return it == rig.regions.end() ? nullptr : &it->second;
}

template <typename F>
void for_region_vertices(const Rig& rig, const char* name, F f) {
  const RigRegion* region = find_region(rig, name);
  if (!region) return;
  if (!region->vertex_list.empty()) {
    for (int v : region->vertex_list) f(v);
    return;
  }
  for (int v = std::max(0, region->first_vertex); v <= std::min(region->last_vertex, rig.vertex_count - 1); ++v) f(v);
}

void mix(float* rgb, const double* colour, double amount) {
  for (int c = 0; c < 3; ++c) rgb[c] = static_cast<float>(rgb[c] + amount * (colour[c] - rgb[c]));
}

// Sclera, iris and pupil by the angle from the eyeball's centre to the front pole (+z, where it looks).
void colour_eyeball(const Rig& rig, const char* name, const double* iris, std::vector<float>& albedo) {
  double centre[3] = {0, 0, 0};
  int count = 0;
  for_region_vertices(rig, name, [&](int v) {
    for (int c = 0; c < 3; ++c) centre[c] += rig.neutral[3 * v + c];
    ++count;
  });
  if (count == 0) return;
  for (double& c : centre) c /= count;
  const double sclera[3] = {0.62, 0.60, 0.57}, pupil[3] = {0.01, 0.01, 0.01};
  for_region_vertices(rig, name, [&](int v) {
    const double d[3] = {rig.neutral[3 * v] - centre[0], rig.neutral[3 * v + 1] - centre[1],
                         rig.neutral[3 * v + 2] - centre[2]};
    const double angle = std::acos(std::clamp(d[2] / std::max(1e-9, std::hypot(d[0], d[1], d[2])), -1.0, 1.0));
    float* rgb = &albedo[3 * v];
    std::copy(sclera, sclera + 3, rgb);
    mix(rgb, iris, 1.0 - smoothstep((angle - 0.38) / 0.06));
    mix(rgb, pupil, 1.0 - smoothstep((angle - 0.16) / 0.04));
  });
}

bool ends_with(const std::string& s, const char* suffix) {
  const std::string t(suffix);
  return s.size() >= t.size() && s.compare(s.size() - t.size(), t.size(), t) == 0;
}

}  // namespace

std::vector<float> skin_albedo(const Rig& rig, std::uint64_t seed) {
  auto rng = random_stream(seed, 0x5ca1ab1e);
  // Linear skin tones from light to dark, interpolated in log space.
  const double light[3] = {0.62, 0.40, 0.30}, dark[3] = {0.16, 0.09, 0.06};
  const double tone_mix = uniform(rng, 0.0, 1.0);
  double skin[3];
  for (int c = 0; c < 3; ++c) skin[c] = std::exp((1 - tone_mix) * std::log(light[c]) + tone_mix * std::log(dark[c]));

  // Low-frequency blotchiness: three plane waves of 3–8 rig units per channel, ±6%.
  struct Wave {
    double direction[3], frequency, phase;
  };
  std::vector<Wave> waves(9);
  for (Wave& w : waves) {
    double d[3] = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
    const double n = std::max(1e-9, std::hypot(d[0], d[1], d[2]));
    for (int c = 0; c < 3; ++c) w.direction[c] = d[c] / n;
    w.frequency = 2 * kPi / uniform(rng, 3.0, 8.0);
    w.phase = uniform(rng, 0, 2 * kPi);
  }

  std::vector<float> albedo(std::size_t(rig.vertex_count) * 3);
  for (int v = 0; v < rig.vertex_count; ++v)
    for (int c = 0; c < 3; ++c) {
      double variation = 0;
      for (int k = 0; k < 3; ++k) {
        const Wave& w = waves[3 * c + k];
        const float* x = &rig.neutral[3 * v];
        variation += std::sin(w.frequency * (w.direction[0] * x[0] + w.direction[1] * x[1] + w.direction[2] * x[2]) + w.phase);
      }
      albedo[3 * v + c] = static_cast<float>(skin[c] * (1.0 + 0.02 * variation));
    }

  // Lips and brows from the landmarks, on the front of the face only (the back of the head shares x, y).
  const auto landmarks = rig.landmarks.find("ibug68");
  if (landmarks != rig.landmarks.end() && landmarks->second.size() == 68) {
    auto point = [&](int i) {
      const int v = landmarks->second[i];
      return Point2{rig.neutral[3 * v], rig.neutral[3 * v + 1]};
    };
    auto depth = [&](int i) { return double(rig.neutral[3 * landmarks->second[i] + 2]); };
    std::vector<Point2> lips, brow_right, brow_left;
    for (int i = 48; i < 60; ++i) lips.push_back(point(i));
    for (int i = 17; i < 22; ++i) brow_right.push_back(point(i));
    for (int i = 22; i < 27; ++i) brow_left.push_back(point(i));
    const double front = std::min({depth(17), depth(26), depth(48), depth(54)}) - 2.5;
    const double lip_colour[3] = {skin[0] * 0.8, skin[1] * 0.48, skin[2] * 0.5};
    const double brow_colour[3] = {skin[0] * 0.3, skin[1] * 0.28, skin[2] * 0.27};
    // The face's width scales the feature sizes (ICT: about 15 cm between the jaw's ends).
    const double scale = std::hypot(point(16).x - point(0).x, point(16).y - point(0).y) / 15.0;
    for_region_vertices(rig, "face", [&](int v) {
      if (rig.neutral[3 * v + 2] < front) return;
      const Point2 p{rig.neutral[3 * v], rig.neutral[3 * v + 1]};
      float* rgb = &albedo[3 * v];
      mix(rgb, lip_colour, 1.0 - smoothstep((polygon_distance(p, lips) + 0.1 * scale) / (0.25 * scale)));
      const double brow = std::min(polyline_distance(p, brow_right), polyline_distance(p, brow_left));
      mix(rgb, brow_colour, 0.85 * (1.0 - smoothstep((brow - 0.3 * scale) / (0.3 * scale))));
    });

    // Makeup dots: small dark blobs on the front of the face, away from the lips.
    std::vector<int> candidates;
    for_region_vertices(rig, "face", [&](int v) {
      const Point2 p{rig.neutral[3 * v], rig.neutral[3 * v + 1]};
      if (rig.neutral[3 * v + 2] >= front && polygon_distance(p, lips) > 1.0 * scale) candidates.push_back(v);
    });
    const double dot_colour[3] = {skin[0] * 0.35, skin[1] * 0.3, skin[2] * 0.3};
    for (int dot = 0; dot < 12 && !candidates.empty(); ++dot) {
      const int centre = candidates[std::uniform_int_distribution<std::size_t>(0, candidates.size() - 1)(rng)];
      const double radius = uniform(rng, 0.2, 0.45) * scale;
      const float* c = &rig.neutral[3 * centre];
      for (int v : candidates) {
        const float* x = &rig.neutral[3 * v];
        const double d = std::hypot(x[0] - c[0], x[1] - c[1], x[2] - c[2]);
        if (d < radius) mix(&albedo[3 * v], dot_colour, 1.0 - smoothstep(d / radius));
      }
    }
  }

  // The regions inside the head.
  auto paint = [&](const char* name, const double* colour) {
    for_region_vertices(rig, name, [&](int v) { std::copy(colour, colour + 3, &albedo[3 * v]); });
  };
  const double socket[3] = {skin[0] * 0.45, skin[1] * 0.3, skin[2] * 0.3};
  const double mouth[3] = {0.22, 0.06, 0.05}, gums[3] = {0.42, 0.12, 0.12}, teeth[3] = {0.62, 0.58, 0.48};
  paint("mouth_socket", mouth);
  paint("gums_tongue", gums);
  paint("teeth", teeth);
  for (const auto& [name, region] : rig.regions)
    if (name.rfind("eye_socket", 0) == 0) paint(name.c_str(), socket);
  const double iris[3] = {uniform(rng, 0.04, 0.12), uniform(rng, 0.03, 0.08), uniform(rng, 0.01, 0.05)};
  for (const auto& [name, region] : rig.regions)
    if (name.rfind("eyeball", 0) == 0 && (ends_with(name, "left") || ends_with(name, "right")))
      colour_eyeball(rig, name.c_str(), iris, albedo);
  return albedo;
}

ShLight directional_light(const std::array<float, 3>& towards, float strength, const std::array<float, 3>& tint) {
  float d[3] = {towards[0], towards[1], towards[2]};
  const float length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(length > 0)) throw Error(ErrorKind::kUsage, "a directional light needs a non-zero direction");
  for (float& c : d) c /= length;
  // A distant light of radiant intensity π·s has radiance coefficients π·s·Y_k(d); folding the cosine lobe
  // in turns them into irradiance/π, which is s·max(0, n·d) up to the band-2 truncation.
  float y[FL_SH_COUNT];
  fl_sh_basis(d, y);
  ShLight radiance{};
  for (int k = 0; k < FL_SH_COUNT; ++k)
    for (int c = 0; c < 3; ++c) radiance[k][c] = static_cast<float>(kPi) * strength * tint[c] * y[k];
  return irradiance_from_radiance(radiance);
}

namespace {

// What key_fill_light draws from its seed: a key from above one side of the camera, a dimmer fill from the other
// side and an ambient term. Camera space: toward the light is −z (the camera's side), up is −y.
struct KeyFillDraw {
  std::array<float, 3> key_towards, fill_towards;
  float key, fill, ambient;
};
constexpr std::array<float, 3> kKeyTint{1.0f, 0.94f, 0.86f}, kFillTint{0.86f, 0.93f, 1.0f};

KeyFillDraw draw_key_fill(std::uint64_t seed) {
  auto rng = random_stream(seed, 0x11647);
  const float side = uniform(rng, 0.0, 1.0) < 0.5 ? -1.0f : 1.0f;
  const float key_x = side * static_cast<float>(uniform(rng, 0.4, 0.9)), key_up = static_cast<float>(uniform(rng, 0.2, 0.6));
  const float fill_x = -side * static_cast<float>(uniform(rng, 0.6, 1.2)), fill_up = static_cast<float>(uniform(rng, -0.1, 0.2));
  const float key = static_cast<float>(uniform(rng, 0.75, 0.95)), fill = static_cast<float>(uniform(rng, 0.2, 0.35));
  const float ambient = static_cast<float>(uniform(rng, 0.12, 0.2));
  return {{key_x, -key_up, -1.0f}, {fill_x, -fill_up, -1.0f}, key, fill, ambient};
}

void add(ShLight& sum, const ShLight& light) {
  for (int k = 0; k < FL_SH_COUNT; ++k)
    for (int c = 0; c < 3; ++c) sum[k][c] += light[k][c];
}

ShLight fill_and_ambient(const KeyFillDraw& draw, ShLight light) {
  add(light, directional_light(draw.fill_towards, draw.fill, kFillTint));
  add(light, constant_light(draw.ambient, draw.ambient, draw.ambient));
  return light;
}

}  // namespace

ShLight key_fill_light(std::uint64_t seed) {
  const KeyFillDraw draw = draw_key_fill(seed);
  return fill_and_ambient(draw, directional_light(draw.key_towards, draw.key, kKeyTint));
}

KeyAndFillLight key_and_fill_light(std::uint64_t seed) {
  const KeyFillDraw draw = draw_key_fill(seed);
  KeyAndFillLight lights;
  lights.fill = fill_and_ambient(draw, ShLight{});
  // directional_light(d, s, tint) holds the SH projection (bands 0–2) of irradiance/π = s·tint·max(0, n·d); the
  // key adds K·max(0, n·d) in the same units (facelab/key_light.h). K = s·tint is therefore the same light with
  // its higher bands kept: bands 0–2 of the two agree exactly, and an unshadowed surface differs only by the
  // band-2 truncation's ripple (directional_light's comment), besides the cast shadows the key adds.
  lights.key.direction = normalised_direction(draw.key_towards, "the key's direction");
  for (int c = 0; c < 3; ++c) lights.key.radiance[c] = draw.key * kKeyTint[c];
  return lights;
}

Image synthetic_background(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(std::size_t(width) * height * 3);
  const float top[3] = {0.20f, 0.22f, 0.26f}, bottom[3] = {0.05f, 0.05f, 0.06f};
  for (int y = 0; y < height; ++y) {
    const float s = (y + 0.5f) / height;
    for (int x = 0; x < width; ++x) {
      const float edge = 1.0f - 0.25f * std::abs((x + 0.5f) / width - 0.5f);
      for (int c = 0; c < 3; ++c) image.pixel(x, y)[c] = edge * (top[c] + s * (bottom[c] - top[c]));
    }
  }
  return image;
}

void add_sensor_noise(Image& image, double sigma, std::uint64_t seed, int frame) {
  if (sigma <= 0) return;
  auto rng = random_stream(seed, 0x9015e000000ull + static_cast<std::uint32_t>(frame));
  std::normal_distribution<float> noise(0.0f, static_cast<float>(sigma));
  for (float& v : image.rgb) v += noise(rng);
}

Vec3 framing_translation(const Rig& rig, const Intrinsics& camera, double face_height, double yaw_deg) {
  const auto it = rig.landmarks.find("ibug68");
  if (it == rig.landmarks.end() || it->second.empty())
    throw Error(ErrorKind::kValidation, "the rig has no ibug68 landmarks to frame the face with")
        .file(rig.source.string()).key("landmarks.ibug68");
  double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
  for (int v : it->second)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], double(rig.neutral[3 * v + c]));
      hi[c] = std::max(hi[c], double(rig.neutral[3 * v + c]));
    }
  const double depth = camera.fy * (hi[1] - lo[1]) / (face_height * camera.height);
  const Vec3 front = Pose{}.to_camera({0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), hi[2]});
  // The landmarks' centre c sits at R₀·c + t at yaw 0; Ry·R₀·c + t' puts it there at any yaw.
  const Vec3 centre = Pose{}.to_camera({0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])});
  const double yaw = yaw_deg * kPi / 180.0;
  const double shift_x = centre[0] - (std::cos(yaw) * centre[0] + std::sin(yaw) * centre[2]);
  const double shift_z = centre[2] - (-std::sin(yaw) * centre[0] + std::cos(yaw) * centre[2]);
  return {shift_x - front[0], -front[1], (depth - front[2]) + shift_z};  // the shifts are exactly 0 at yaw 0
}

namespace {

void check_options(const SynthOptions& o) {
  auto usage = [](const std::string& what) { return Error(ErrorKind::kUsage, what); };
  if (o.frames < 1) throw usage("synth needs at least one frame (--frames)");
  if (o.frames > 9999) throw usage("synth numbers plates with 4 digits: at most 9999 frames (--frames)");
  if (o.width < 16 || o.height < 16) throw usage("the plate size must be at least 16×16 (--size)");
  if (!(o.fov_y_deg > 1 && o.fov_y_deg < 170)) throw usage("the vertical field of view must lie in (1, 170) degrees (--fov)");
  if (!(o.noise_sigma >= 0)) throw usage("the noise sigma must be >= 0 (--noise)");
  if (!(o.specular >= 0 && o.specular <= kMaxSpecular))
    throw usage("the specular scale must lie in [0, " + std::to_string(int(kMaxSpecular)) + "] (--specular)");
  if (!(std::abs(o.yaw_deg) < 90)) throw usage("the head's yaw must lie in (-90, 90) degrees (--yaw)");
  if (!(o.yaw_range_deg >= 0 && o.yaw_range_deg < 90)) throw usage("the yaw range must lie in [0, 90) degrees (--yaw-range)");
  if (!(o.face_height > 0 && o.face_height < 1.5)) throw usage("face_height must lie in (0, 1.5)");
  if (!(o.fps > 0)) throw usage("fps must be > 0");
  if (o.identity_modes < -1) throw usage("identity modes must be -1 (all) or a count (--identity-modes)");
  if (o.actors < 1 || o.actors > 8) throw usage("synth renders 1 to 8 actors (--actors)");
}

// Plates of an earlier run with more frames would extend the sequence beyond shot.json's range.
void remove_sequence(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    int number = 0;
    char tail = 0;
    if (std::sscanf(name.c_str(), "plate.%4d.ex%c", &number, &tail) == 2 && name.size() == 14 && ends_with(name, ".exr"))
      fs::remove(entry.path(), ec);
  }
}

fs::path frame_path(const fs::path& folder, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "plate.%04d.exr", frame);
  return folder / name;
}

std::array<double, 4> landmark_box(const RigEvaluation& evaluation, const std::vector<int>& landmarks,
                                   const Intrinsics& camera) {
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (int v : landmarks) {
    x0 = std::min(x0, double(evaluation.pixels[2 * v]));
    x1 = std::max(x1, double(evaluation.pixels[2 * v]));
    y0 = std::min(y0, double(evaluation.pixels[2 * v + 1]));
    y1 = std::max(y1, double(evaluation.pixels[2 * v + 1]));
  }
  // A detector's box reaches a little beyond the landmarks.
  const double mx = 0.1 * (x1 - x0), my = 0.1 * (y1 - y0);
  return {std::max(0.0, x0 - mx), std::max(0.0, y0 - my), std::min(double(camera.width), x1 + mx),
          std::min(double(camera.height), y1 + my)};
}

// One actor of the shot: its performance and looks, its renderer and what the ground truth says of it.
struct SynthActor {
  std::string name;
  Performance performance;
  RigCoefficients coefficients;
  std::vector<float> albedo;
  std::unique_ptr<RigRenderer> renderer;
  SolvedActor truth;
  std::optional<ActorHint> hint;
};

// The single actor draws from the shot's seed, so that one-actor shots stay as they were; the others from
// seeds of their own.
std::uint64_t actor_seed(std::uint64_t seed, int index) {
  return index == 0 ? seed : random_stream(seed, 0xac7000 + static_cast<std::uint64_t>(index))();
}

// Where actor `index` of `count` stands: its head centre's offset from the plate's centre, as a fraction of
// the plate width, at the first and the last frame (the same without crossing).
std::array<double, 2> actor_offsets(int index, int count, bool cross) {
  const double start = (index + 0.5) / count - 0.5;
  return {start, cross ? -start : start};
}

// Replaces the plate's pixels that `shaded` covers where it is nearer than what the plate holds already
// (`depth`: camera-space z per plate pixel, infinity where only background).
void composite_nearer(const ShadedImage& shaded, const VisibilityBuffer& visibility, Image& plate,
                      std::vector<float>& depth) {
  const PixelRegion& r = shaded.region;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const long i = long(y - r.y0) * r.width() + (x - r.x0);
      float& nearest = depth[std::size_t(y) * plate.width + x];
      if (shaded.mask[i] == 0.0f || !(visibility.depth[i] < nearest)) continue;
      nearest = visibility.depth[i];
      float* p = plate.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = shaded.rgb[3 * i + c];
    }
}

}  // namespace

SynthResult synthesise_shot(compute::Context& context, const SynthOptions& options) {
  check_options(options);
  RigLoadOptions load;
  load.identity_modes = options.identity_modes;
  const Rig rig = load_rig(options.rig, load);
  const int modes = rig.identity_count();

  const fs::path out = fs::absolute(options.out).lexically_normal();
  const Intrinsics camera = Intrinsics::from_fov_y(options.fov_y_deg, options.width, options.height);
  // With key_shadows the key light is rendered as a key, with its cast shadows, the SH light holding the rest.
  const KeyAndFillLight split = key_and_fill_light(options.seed);
  const ShLight light = options.key_shadows ? split.fill : key_fill_light(options.seed);
  const KeyLight key = options.key_shadows ? split.key : KeyLight{};
  const Image background = synthetic_background(options.width, options.height);

  SynthResult result;
  result.shot = out / "shot.json";
  result.ground_truth = out / "gt.json";
  result.plates = out / "plates" / "plate.%04d.exr";
  if (options.keep_clean) result.clean_plates = out / "clean" / "plate.%04d.exr";
  remove_sequence(out / "plates");
  remove_sequence(out / "clean");

  std::vector<SynthActor> actors(options.actors);
  for (int k = 0; k < options.actors; ++k) {
    SynthActor& actor = actors[k];
    const std::uint64_t seed = actor_seed(options.seed, k);
    actor.name = options.actors == 1 ? options.actor : "actor" + std::to_string(k + 1);

    PerformanceOptions motion;
    motion.seed = seed;
    motion.frames = options.frames;
    motion.fps = options.fps;
    motion.yaw_deg = options.yaw_deg;
    motion.yaw_range_deg = options.yaw_range_deg;
    motion.pitch_range_deg = std::min(options.yaw_range_deg, 8.0);
    motion.roll_range_deg = std::min(options.yaw_range_deg, 4.0);
    const std::array<double, 2> offsets = actor_offsets(k, options.actors, options.cross);
    if (options.actors == 1) {
      motion.rest_translation = framing_translation(rig, camera, options.face_height, options.yaw_deg);
    } else {
      // Farther by 1.25× per actor: framed for a face that much smaller, then moved sideways at its depth.
      motion.rest_translation = framing_translation(rig, camera, options.face_height / (1 + 0.25 * k), options.yaw_deg);
      motion.rest_translation[0] += offsets[0] * camera.width * motion.rest_translation[2] / camera.fx;
    }
    actor.performance = generate_performance(rig.expression_names, motion);
    for (int i = 0; i < options.frames && offsets[1] != offsets[0]; ++i) {
      const double s = options.frames > 1 ? smoothstep(double(i) / (options.frames - 1)) : 0.0;
      Pose& pose = actor.performance.frames[i].pose;
      pose.translation[0] += s * (offsets[1] - offsets[0]) * camera.width * motion.rest_translation[2] / camera.fx;
    }

    auto rng = random_stream(seed, 0x1de);
    std::normal_distribution<float> mode(0.0f, rig.identity_weight_stddev);
    actor.coefficients.identity.resize(modes);
    for (float& a : actor.coefficients.identity) a = mode(rng);
    actor.albedo = skin_albedo(rig, seed);
    actor.renderer = std::make_unique<RigRenderer>(context, rig, modes, actor.albedo);

    const fs::path albedo = out / (actor.name + ".albedo.exr");
    result.albedos.push_back(albedo);
    SolvedActor& truth = actor.truth;
    truth.name = actor.name;
    truth.rig = fs::absolute(rig.source).lexically_normal().lexically_relative(out).string();
    truth.rig_hash = rig.content_hash;
    truth.expressions = rig.expression_names;
    truth.identity.assign(actor.coefficients.identity.begin(), actor.coefficients.identity.end());
    truth.albedo = albedo.filename().string();
    truth.specular = options.specular;
    truth.light = Light(9);
    for (int band = 0; band < 9; ++band)
      for (int c = 0; c < 3; ++c) (*truth.light)[band][c] = light[band][c];
    if (key.on()) truth.key = key;
  }
  result.albedo = result.albedos.front();

  const auto ibug = rig.landmarks.find("ibug68");
  double total_ms = 0;
  for (int i = 0; i < options.frames; ++i) {
    const int frame = i + 1;
    Image plate = background;
    std::vector<float> depth(std::size_t(options.width) * options.height, std::numeric_limits<float>::infinity());
    std::string yaws;
    for (SynthActor& actor : actors) {
      const PerformanceFrame& p = actor.performance.frames[i];
      actor.coefficients.expressions = p.weights;
      const auto start = std::chrono::steady_clock::now();
      actor.renderer->render(actor.coefficients, p.pose, camera, light, static_cast<float>(options.specular), key);
      total_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (i == 0 && ibug != rig.landmarks.end())
        actor.hint = ActorHint{frame, landmark_box(actor.renderer->evaluation(), ibug->second, camera)};
      composite_nearer(actor.renderer->shaded(), actor.renderer->visibility(), plate, depth);

      SolvedFrame solved;
      solved.frame = frame;
      solved.pose = p.pose;
      solved.weights.assign(p.weights.begin(), p.weights.end());
      actor.truth.frames.push_back(solved);
      yaws += (yaws.empty() ? "" : "/") + std::to_string(std::lround(p.yaw_deg));
    }
    if (options.keep_clean) write_image(frame_path(out / "clean", frame), plate);
    add_sensor_noise(plate, options.noise_sigma, options.seed, frame);
    write_image(frame_path(out / "plates", frame), plate);
    log::info("synth: frame ", frame, "/", options.frames, "  yaw ", yaws, "°  render ",
              total_ms / (i + 1), " ms/frame");
  }
  result.frames = options.frames;
  result.render_ms = total_ms / options.frames;

  Shot shot;
  shot.name = options.name;
  shot.plates.path = result.plates;
  shot.plates.first_frame = 1;
  shot.plates.colour_space = ColourSpace::kLinear;
  shot.frames = {1, options.frames};
  shot.fps = std::floor(options.fps) == options.fps ? std::array<long, 2>{long(options.fps), 1}
                                                    : std::array<long, 2>{std::lround(options.fps * 1000), 1000};
  shot.camera = camera;
  Solution gt;
  gt.shot = "shot.json";
  gt.camera = camera;
  for (std::size_t k = 0; k < actors.size(); ++k) {
    write_vertex_albedo(result.albedos[k], actors[k].albedo);
    ActorSpec spec;
    spec.name = actors[k].name;
    spec.rig = fs::absolute(rig.source).lexically_normal();
    spec.identity = "unknown";
    spec.hint = actors[k].hint;
    spec.specular = options.specular;
    shot.actors.push_back(spec);
    gt.actors.push_back(std::move(actors[k].truth));
  }
  write_shot(result.shot, shot);
  write_solution(result.ground_truth, gt);
  return result;
}

}  // namespace facelab
