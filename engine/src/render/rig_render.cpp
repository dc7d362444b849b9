#include "facelab/rig_render.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>

#include "facelab/error.h"
#include "facelab/normals.h"
#include "image_encoding.h"

namespace facelab {
namespace fs = std::filesystem;

struct RigRenderer::Device {
  Device(compute::Context& context, const Rig& rig, int identity_modes, const std::vector<std::int32_t>& ids,
         const std::vector<float>& albedo_values)
      : context(context),
        evaluator(context, rig, identity_modes),
        normals(context, rig.triangles, rig.vertex_count, build_vertex_triangles(rig.triangles, rig.vertex_count, ids)),
        rasteriser(context),
        shader(context),
        triangles(compute::upload(context, rig.triangles, "the rig's triangles")),
        triangle_ids(compute::upload(context, ids, "the rendered triangle ids")),
        albedo(compute::upload(context, albedo_values, "the per-vertex albedo")) {}

  compute::Context& context;
  RigEvaluator evaluator;
  NormalsKernel normals;
  Rasteriser rasteriser;
  Shader shader;
  cl::Buffer triangles, triangle_ids, albedo;
  cl::Buffer key_visibility;  // one float per pixel of the region
  std::size_t key_visibility_capacity = 0;
};

RigRenderer::RigRenderer(compute::Context& context, const Rig& rig, int identity_modes,
                         const std::vector<float>& albedo)
    : triangles_(rig.triangles),
      triangle_ids_(opaque_triangles(rig)),
      key_occluders_(rig.triangles, rig.vertex_count, triangle_ids_) {
  if (albedo.size() != static_cast<std::size_t>(rig.vertex_count) * 3)
    throw Error(ErrorKind::kUsage, "the albedo holds " + std::to_string(albedo.size()) + " values; the rig's " +
                                       std::to_string(rig.vertex_count) + " vertices need 3 each")
        .file(rig.source.string());
  std::vector<std::uint8_t> used(rig.vertex_count, 0);
  for (std::int32_t t : triangle_ids_)
    for (int k = 0; k < 3; ++k) used[rig.triangles[3 * t + k]] = 1;
  for (int v = 0; v < rig.vertex_count; ++v)
    if (used[v]) rendered_vertices_.push_back(v);
  device_ = std::make_unique<Device>(context, rig, identity_modes, triangle_ids_, albedo);
}

RigRenderer::~RigRenderer() = default;

void RigRenderer::render(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera,
                         const ShLight& light, float specular, const KeyLight& key) {
  Device& d = *device_;
  d.evaluator.evaluate(coefficients, pose, camera);
  evaluation_ = d.evaluator.read();
  key_visibility_.clear();
  const PixelRegion region = bounding_region(evaluation_.pixels, rendered_vertices_, camera.width, camera.height);
  if (region.pixel_count() <= 0) {
    visibility_ = VisibilityBuffer{};
    visibility_.region = region;
    shaded_ = ShadedImage{};
    shaded_.region = region;
    return;
  }
  d.normals.compute(d.evaluator.camera_positions());
  d.rasteriser.rasterise(d.evaluator.camera_positions(), d.triangles, d.triangle_ids,
                         static_cast<int>(triangle_ids_.size()), camera, region);
  visibility_ = d.rasteriser.read();
  const cl::Buffer* key_visibility = nullptr;
  if (key.on()) {
    key_occluders_.update(evaluation_.camera_positions);
    key_visibility_ = key_occluders_.key_visibility(evaluation_.camera_positions, triangles_, visibility_.triangle,
                                                    visibility_.barycentrics, key.direction);
    compute::write(d.context, d.key_visibility, d.key_visibility_capacity, key_visibility_, "the key visibility",
                   "shade");
    key_visibility = &d.key_visibility;
  }
  d.shader.shade(region, d.rasteriser.triangle_buffer(), d.rasteriser.barycentric_buffer(), d.triangles,
                 d.evaluator.camera_positions(), d.normals.normals(), d.albedo, light, key, key_visibility, specular);
  shaded_ = d.shader.read();
}

void composite(const ShadedImage& shaded, Image& plate) {
  const PixelRegion& r = shaded.region;
  if (r.x0 < 0 || r.y0 < 0 || r.x1 > plate.width || r.y1 > plate.height)
    throw Error(ErrorKind::kUsage, "the shaded region lies outside the " + std::to_string(plate.width) + "×" +
                                       std::to_string(plate.height) + " plate");
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const long i = long(y - r.y0) * r.width() + (x - r.x0);
      if (shaded.mask[i] == 0.0f) continue;
      float* p = plate.pixel(x, y);
      for (int c = 0; c < 3; ++c) p[c] = shaded.rgb[3 * i + c];
    }
}

void write_vertex_albedo(const fs::path& path, const std::vector<float>& albedo) {
  const std::string where = path.string();
  if (albedo.empty() || albedo.size() % 3 != 0)
    throw Error(ErrorKind::kUsage, "an albedo of " + std::to_string(albedo.size()) +
                                       " values is not 3 per vertex").file(where);
  const int vertex_count = static_cast<int>(albedo.size() / 3);
  const int height = (vertex_count + kVertexAlbedoWidth - 1) / kVertexAlbedoWidth;
  std::vector<float> pixels(std::size_t(kVertexAlbedoWidth) * height * 3, 0.0f);
  std::copy(albedo.begin(), albedo.end(), pixels.begin());

  OIIO::ImageSpec spec(kVertexAlbedoWidth, height, 3, OIIO::TypeDesc::FLOAT);
  spec.attribute("oiio:ColorSpace", "Linear");
  spec.attribute("facelab:vertex_count", vertex_count);
  write_image_atomic(path, spec, OIIO::TypeDesc::FLOAT, pixels.data());
}

std::vector<float> read_vertex_albedo(const fs::path& path, int vertex_count) {
  const std::string where = path.string();
  auto in = OIIO::ImageInput::open(where);
  if (!in) throw Error(ErrorKind::kIo, "cannot open the albedo: " + OIIO::geterror()).file(where);
  const OIIO::ImageSpec& spec = in->spec();
  const int stored = spec.get_int_attribute("facelab:vertex_count", -1);
  if (spec.width != kVertexAlbedoWidth || spec.nchannels < 3 || stored < 0)
    throw Error(ErrorKind::kFormat, "not a per-vertex albedo (" + std::to_string(kVertexAlbedoWidth) +
                                        " px wide RGB with facelab:vertex_count)").file(where);
  if (stored != vertex_count || spec.height != (vertex_count + kVertexAlbedoWidth - 1) / kVertexAlbedoWidth)
    throw Error(ErrorKind::kValidation, "the albedo holds " + std::to_string(stored) + " vertices; the rig has " +
                                            std::to_string(vertex_count)).file(where);
  std::vector<float> pixels(std::size_t(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pixels.data()))
    throw Error(ErrorKind::kIo, "cannot read the albedo: " + in->geterror()).file(where);
  pixels.resize(std::size_t(vertex_count) * 3);
  return pixels;
}

}  // namespace facelab
