#include "facelab/review_render.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "facelab/colour.h"
#include "facelab/error.h"
#include "facelab/log.h"
#include "facelab/rig.h"
#include "facelab/rig_render.h"
#include "facelab/synth.h"
#include "facelab/vertex_visibility.h"
#include "image_encoding.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

std::string numbered(const std::string& actor, const char* kind, int frame, const char* extension) {
  char number[16];
  std::snprintf(number, sizeof(number), "%04d", frame);
  return actor + (kind[0] ? std::string(".") + kind : std::string()) + "." + number + "." + extension;
}

// The linear plate as 8-bit display sRGB, top row first, RGB.
cv::Mat to_srgb8(const std::vector<float>& rgb, int width, int height) {
  cv::Mat out(height, width, CV_8UC3);
  for (int y = 0; y < height; ++y) {
    auto* row = out.ptr<std::uint8_t>(y);
    for (int i = 0; i < width * 3; ++i)
      row[i] = static_cast<std::uint8_t>(
          std::lround(std::clamp(linear_to_srgb(rgb[std::size_t(y) * width * 3 + i]), 0.0f, 1.0f) * 255.0f));
  }
  return out;
}

// OpenCV draws with integer coordinates at pixel centres; continuous coordinates (DESIGN.md §4) put them at
// +0.5. With 4 fractional bits (drawing shift 4) lines keep their sub-pixel position.
constexpr int kShift = 4;
cv::Point to_cv(const float* pixel) {
  return {static_cast<int>(std::lround((pixel[0] - 0.5f) * (1 << kShift))),
          static_cast<int>(std::lround((pixel[1] - 0.5f) * (1 << kShift)))};
}

void draw_landmarks(cv::Mat& image, const RigEvaluation& evaluation, const std::vector<int>& landmarks,
                    const std::vector<std::uint8_t>& visible) {
  // A marker a fraction of the face: at 176×144 the face is ~60 px across.
  const int radius = std::max(1, image.rows / 200);
  const cv::Scalar colour(255, 210, 40);
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const float* p = &evaluation.pixels[2 * landmarks[i]];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1])) continue;
    if (visible[i]) cv::circle(image, to_cv(p), radius << kShift, colour, cv::FILLED, cv::LINE_AA, kShift);
    else cv::circle(image, to_cv(p), radius << kShift, colour, 1, cv::LINE_AA, kShift);
  }
}

void write_srgb(const fs::path& path, const cv::Mat& rgb) {
  OIIO::ImageSpec spec(rgb.cols, rgb.rows, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  write_image_atomic(path, spec, OIIO::TypeDesc::UINT8, rgb.data);
}

struct ActorScene {
  const SolvedActor* solved = nullptr;
  Rig rig;
  std::unique_ptr<RigRenderer> renderer;
  std::unique_ptr<VertexVisibility> visibility;
  std::vector<int> expression_slot;  // per solution expression, its index in the rig
  std::vector<int> landmarks;
};

ActorScene prepare_actor(compute::Context& context, const Shot& shot, const SolvedActor& solved, int index,
                         const fs::path& solution_file) {
  const std::string file = solution_file.string();
  const std::string key = "actors[" + std::to_string(index) + "]";
  const fs::path folder = fs::absolute(solution_file).parent_path();
  ActorScene scene;
  scene.solved = &solved;
  fs::path rig_path = solved.rig.empty() ? fs::path() : folder / solved.rig;
  if (rig_path.empty()) {
    for (const ActorSpec& spec : shot.actors)
      if (spec.name == solved.name) rig_path = spec.rig;
    if (rig_path.empty())
      throw Error(ErrorKind::kValidation, "actor '" + solved.name + "' names no rig, nor does the shot")
          .file(file).key(key + ".rig");
  }
  RigLoadOptions load;
  load.identity_modes = static_cast<int>(solved.identity.size());
  scene.rig = load_rig(rig_path, load);
  if (!solved.rig_hash.empty() && solved.rig_hash != scene.rig.content_hash)
    log::warning(file, ": ", key, ".rig_hash: the rig has changed since the solve (", solved.rig_hash, " vs ",
                 scene.rig.content_hash, ")");
  for (std::size_t i = 0; i < solved.expressions.size(); ++i) {
    const int slot = scene.rig.expression_index(solved.expressions[i]);
    if (slot < 0)
      throw Error(ErrorKind::kValidation, "the rig has no expression '" + solved.expressions[i] + "'")
          .file(file).key(key + ".expressions[" + std::to_string(i) + "]");
    scene.expression_slot.push_back(slot);
  }
  std::vector<float> albedo(std::size_t(scene.rig.vertex_count) * 3, 0.5f);
  if (!solved.albedo.empty()) albedo = read_vertex_albedo(folder / solved.albedo, scene.rig.vertex_count);
  scene.renderer = std::make_unique<RigRenderer>(context, scene.rig, scene.rig.identity_count(), albedo);
  scene.visibility = std::make_unique<VertexVisibility>(scene.rig.triangles, scene.rig.vertex_count,
                                                        opaque_triangles(scene.rig));
  const auto ibug = scene.rig.landmarks.find("ibug68");
  if (ibug != scene.rig.landmarks.end()) scene.landmarks = ibug->second;
  return scene;
}

ShLight to_sh_light(const Light& light) {
  ShLight sh{};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) sh[k][c] = static_cast<float>(light[k][c]);
  return sh;
}

}  // namespace

ShLight review_light() {
  ShLight light = directional_light({0.0f, -0.35f, -1.0f}, 0.75f, {1.0f, 1.0f, 1.0f});
  const ShLight ambient = constant_light(0.25f, 0.25f, 0.25f);
  for (int c = 0; c < 3; ++c) light[0][c] += ambient[0][c];
  return light;
}

ReviewLayers review_layers(const VisibilityBuffer& visibility, const ShadedImage& shaded, const Image& plate) {
  const PixelRegion& r = visibility.region;
  if (shaded.region.x0 != r.x0 || shaded.region.y0 != r.y0 || shaded.region.x1 != r.x1 || shaded.region.y1 != r.y1)
    throw Error(ErrorKind::kUsage, "the shading and the visibility buffer cover different regions");
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > plate.width || r.y1 > plate.height)
    throw Error(ErrorKind::kUsage, "the rendered region lies outside the plate");
  ReviewLayers layers;
  layers.plate_width = plate.width;
  layers.plate_height = plate.height;
  layers.region = r;
  const long n = r.pixel_count();
  layers.rgb.assign(shaded.rgb.begin(), shaded.rgb.begin() + 3 * n);
  layers.mask.assign(shaded.mask.begin(), shaded.mask.begin() + n);
  layers.depth.assign(visibility.depth.begin(), visibility.depth.begin() + n);
  layers.triangle.resize(n);
  layers.residual.assign(3 * n, 0.0f);
  for (long i = 0; i < n; ++i) {
    layers.triangle[i] = static_cast<std::uint32_t>(visibility.triangle[i] + 1);
    if (layers.mask[i] == 0.0f) continue;
    const float* p = plate.pixel(r.x0 + int(i % r.width()), r.y0 + int(i / r.width()));
    for (int c = 0; c < 3; ++c) layers.residual[3 * i + c] = p[c] - layers.rgb[3 * i + c];
  }
  return layers;
}

void write_review_exr(const fs::path& path, const ReviewLayers& layers) {
  const PixelRegion& r = layers.region;
  if (r.pixel_count() <= 0)
    throw Error(ErrorKind::kUsage, "nothing was rendered: an EXR data window cannot be empty").file(path.string());
  const std::vector<std::string> names = {"R",          "G",          "B",          "A",          "depth.Z",
                                          "mask.Y",     "residual.R", "residual.G", "residual.B", "triangle.id"};
  constexpr int kChannels = 10;
  OIIO::ImageSpec spec(r.width(), r.height(), kChannels, OIIO::TypeDesc::FLOAT);
  spec.x = r.x0;
  spec.y = r.y0;
  spec.full_x = 0;
  spec.full_y = 0;
  spec.full_width = layers.plate_width;
  spec.full_height = layers.plate_height;
  spec.channelnames = names;
  spec.channelformats.assign(kChannels, OIIO::TypeDesc::FLOAT);
  spec.channelformats[kChannels - 1] = OIIO::TypeDesc::UINT;
  spec.alpha_channel = 3;
  spec.z_channel = 4;
  spec.attribute("oiio:ColorSpace", "Linear");
  spec.attribute("compression", "zip");
  // Native per-channel data: nine floats and one uint32 per pixel, all 4 bytes wide.
  static_assert(sizeof(float) == sizeof(std::uint32_t), "channels are 4 bytes each");
  std::vector<std::uint32_t> pixels(std::size_t(r.pixel_count()) * kChannels);
  for (long i = 0; i < r.pixel_count(); ++i) {
    const float values[kChannels - 1] = {layers.rgb[3 * i],          layers.rgb[3 * i + 1],      layers.rgb[3 * i + 2],
                                         layers.mask[i],             layers.depth[i],            layers.mask[i],
                                         layers.residual[3 * i],     layers.residual[3 * i + 1], layers.residual[3 * i + 2]};
    std::memcpy(&pixels[std::size_t(i) * kChannels], values, sizeof(values));
    pixels[std::size_t(i) * kChannels + kChannels - 1] = layers.triangle[i];
  }
  write_image_atomic(path, spec, OIIO::TypeDesc::UNKNOWN, pixels.data());
}

ReviewSummary render_review(compute::Context& context, const Shot& shot, const Solution& solution,
                            const fs::path& solution_file, const ReviewOptions& options) {
  const std::array<int, 2> range = options.frames.value_or(shot.frames);
  if (range[0] > range[1] || range[0] < shot.frames[0] || range[1] > shot.frames[1])
    throw Error(ErrorKind::kUsage, "frames " + std::to_string(range[0]) + "-" + std::to_string(range[1]) +
                                       " are not within the shot's " + std::to_string(shot.frames[0]) + "-" +
                                       std::to_string(shot.frames[1]))
        .file(shot.file.string()).key("plates.frames");
  if (!(options.shaded_opacity >= 0.0f && options.shaded_opacity <= 1.0f))
    throw Error(ErrorKind::kUsage, "the shaded opacity must lie in [0, 1]");

  std::vector<ActorScene> actors;
  for (std::size_t i = 0; i < solution.actors.size(); ++i)
    actors.push_back(prepare_actor(context, shot, solution.actors[i], static_cast<int>(i), solution_file));

  Plates plates(shot.plates);
  const char* extension = options.format == ReviewImageFormat::kPng ? "png" : "jpg";
  ReviewSummary summary;
  for (int frame = range[0]; frame <= range[1]; ++frame) {
    const Image& plate = plates.frame(frame);
    // The solve's camera, for the plate it reads (a proxy plate scales it).
    const Intrinsics camera = solution.camera.width > 0 ? solution.camera.scaled_to(plate.width, plate.height)
                                                        : shot.camera.scaled_to(plate.width, plate.height);
    for (ActorScene& actor : actors) {
      const SolvedActor& solved = *actor.solved;
      const SolvedFrame* f = solved.find_frame(frame);
      if (!f || f->status != FrameStatus::kOk || !f->pose) {
        ++summary.skipped;
        continue;
      }
      RigCoefficients coefficients;
      coefficients.expressions.assign(actor.rig.expression_count(), 0.0f);
      for (std::size_t i = 0; i < f->weights.size() && i < actor.expression_slot.size(); ++i)
        coefficients.expressions[actor.expression_slot[i]] = static_cast<float>(f->weights[i]);
      coefficients.identity.assign(solved.identity.begin(), solved.identity.end());
      const ShLight light = f->light ? to_sh_light(*f->light) : solved.light ? to_sh_light(*solved.light) : review_light();
      // As the light: the frame's key, else the actor's, else none (a solution of an SH light alone).
      const KeyLight key = f->key ? *f->key : solved.key.value_or(KeyLight{});
      RigRenderer& renderer = *actor.renderer;
      renderer.render(coefficients, *f->pose, camera, light, static_cast<float>(solved.specular), key);
      const RigEvaluation& evaluation = renderer.evaluation();
      const ShadedImage& shaded = renderer.shaded();
      const PixelRegion& region = shaded.region;

      std::vector<std::uint8_t> visible;
      if (!actor.landmarks.empty()) {
        actor.visibility->update(evaluation.camera_positions);
        visible = actor.visibility->visible(actor.landmarks);
      }

      // Shaded: the render over the plate in linear light, then encoded.
      Image blended = plate;
      const float alpha = options.shaded_opacity;
      for (int y = region.y0; y < region.y1; ++y)
        for (int x = region.x0; x < region.x1; ++x) {
          const long i = long(y - region.y0) * region.width() + (x - region.x0);
          if (shaded.mask[i] == 0.0f) continue;
          float* p = blended.pixel(x, y);
          for (int c = 0; c < 3; ++c) p[c] = (1 - alpha) * p[c] + alpha * shaded.rgb[3 * i + c];
        }
      cv::Mat shaded_image = to_srgb8(blended.rgb, plate.width, plate.height);
      draw_landmarks(shaded_image, evaluation, actor.landmarks, visible);

      // Wireframe: the edges of every triangle that owns a pixel, drawn on a copy and mixed 40/60 with the
      // plate so that the plate stays readable under a dense mesh.
      cv::Mat wire_image = to_srgb8(plate.rgb, plate.width, plate.height);
      cv::Mat lines = wire_image.clone();
      std::vector<std::uint8_t> seen(actor.rig.triangle_count(), 0);
      for (std::int32_t t : renderer.visibility().triangle)
        if (t >= 0) seen[t] = 1;
      const cv::Scalar wire_colour(90, 255, 140);
      for (int t = 0; t < actor.rig.triangle_count(); ++t) {
        if (!seen[t]) continue;
        const std::int32_t* v = &actor.rig.triangles[3 * t];
        for (int k = 0; k < 3; ++k)
          cv::line(lines, to_cv(&evaluation.pixels[2 * v[k]]), to_cv(&evaluation.pixels[2 * v[(k + 1) % 3]]),
                   wire_colour, 1, cv::LINE_AA, kShift);
      }
      cv::addWeighted(lines, 0.4, wire_image, 0.6, 0.0, wire_image);
      draw_landmarks(wire_image, evaluation, actor.landmarks, visible);

      const fs::path shaded_path = options.out / numbered(solved.name, "shaded", frame, extension);
      const fs::path wire_path = options.out / numbered(solved.name, "wire", frame, extension);
      write_srgb(shaded_path, shaded_image);
      write_srgb(wire_path, wire_image);
      summary.files.push_back(shaded_path);
      summary.files.push_back(wire_path);
      if (region.pixel_count() > 0) {
        const fs::path exr_path = options.out / numbered(solved.name, "", frame, "exr");
        write_review_exr(exr_path, review_layers(renderer.visibility(), shaded, plate));
        summary.files.push_back(exr_path);
      } else {
        log::warning("render: frame ", frame, ": actor ", solved.name, " is off the plate: no EXR");
      }
      ++summary.rendered;
      log::info("render: frame ", frame, ": ", solved.name, " (", region.width(), "×", region.height(), " px)");
    }
  }
  return summary;
}

}  // namespace facelab
