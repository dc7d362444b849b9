#include "facelab/shading.h"

#include <array>
#include <string>
#include <tuple>

#include "facelab/error.h"
#include "shared/shading.h"

namespace facelab {
namespace {

constexpr const char* kKernel = "shade";
constexpr long kGroupMultiple = 256;
// The kernel and shared/shading.h read the light as 27 contiguous floats.
static_assert(sizeof(ShLight) == 3 * FL_SH_COUNT * sizeof(float), "ShLight must be 27 packed floats");
static_assert(std::tuple_size<decltype(KeyLight{}.packed())>::value == FL_KEY_FLOATS,
              "KeyLight::packed() must be the FL_KEY_FLOATS the kernels take");

void check_region(const PixelRegion& region) {
  if (region.width() < 0 || region.height() < 0)
    throw Error(ErrorKind::kUsage, "shading region [" + std::to_string(region.x0) + ", " +
                                       std::to_string(region.x1) + ") × [" + std::to_string(region.y0) + ", " +
                                       std::to_string(region.y1) + ") is inverted")
        .kernel(kKernel);
}

// A device buffer smaller than the region would be read past its end by the kernel.
void check_buffer_size(const cl::Buffer& buffer, std::size_t bytes, const std::string& what) {
  const std::size_t size = buffer.getInfo<CL_MEM_SIZE>();
  if (size < bytes)
    throw Error(ErrorKind::kUsage,
                what + " holds " + std::to_string(size) + " bytes; the region needs " + std::to_string(bytes))
        .kernel(kKernel);
}

// Without its visibility an on key would light its cast shadows: a missing shadow, not an error anyone would see.
void check_key_visibility(const KeyLight& key, bool given) {
  if (key.on() && !given)
    throw Error(ErrorKind::kUsage, "the key light is on but no key visibility was given").kernel(kKernel);
}

}  // namespace

ShLight constant_light(float r, float g, float b) {
  ShLight light{};
  light[0] = {r / FL_SH_C0, g / FL_SH_C0, b / FL_SH_C0};
  return light;
}

ShLight irradiance_from_radiance(const ShLight& radiance) {
  // Â_l / π of the clamped cosine lobe per band (Ramamoorthi & Hanrahan 2001).
  constexpr float kBandFactor[3] = {1.0f, 2.0f / 3.0f, 1.0f / 4.0f};
  constexpr int kBand[9] = {0, 1, 1, 1, 2, 2, 2, 2, 2};
  ShLight light{};
  for (int k = 0; k < 9; ++k)
    for (int c = 0; c < 3; ++c) light[k][c] = kBandFactor[kBand[k]] * radiance[k][c];
  return light;
}

Shader::Shader(compute::Context& context) : context_(context) {
  cl_int status = CL_SUCCESS;
  light_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, sizeof(ShLight), nullptr, &status);
  compute::check(status, "allocating the SH light", kKernel);
  key_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, FL_KEY_FLOATS * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the key light", kKernel);
  kernel_ = context_.kernel("shade.cl", kKernel);
}

void Shader::shade(const PixelRegion& region, const cl::Buffer& pixel_triangles,
                   const cl::Buffer& pixel_barycentrics, const cl::Buffer& triangles, const cl::Buffer& positions,
                   const cl::Buffer& normals, const cl::Buffer& albedo, const ShLight& light, const KeyLight& key,
                   const cl::Buffer* key_visibility, float specular) {
  check_region(region);
  check_key_visibility(key, key_visibility != nullptr);
  const long pixels = region.pixel_count();
  region_ = PixelRegion{};
  if (pixels == 0) return;
  check_buffer_size(pixel_triangles, pixels * sizeof(cl_int), "the pixel triangle buffer");
  check_buffer_size(pixel_barycentrics, 2 * pixels * sizeof(float), "the pixel barycentric buffer");
  if (key_visibility) check_buffer_size(*key_visibility, pixels * sizeof(float), "the key visibility buffer");
  if (pixels > capacity_) {
    cl_int status = CL_SUCCESS;
    rgb_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, 3 * pixels * sizeof(float), nullptr, &status);
    compute::check(status, "allocating the shaded colour", kKernel);
    mask_ = cl::Buffer(context_.context(), CL_MEM_READ_WRITE, pixels * sizeof(float), nullptr, &status);
    compute::check(status, "allocating the shaded mask", kKernel);
    capacity_ = pixels;
  }

  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueWriteBuffer(light_, CL_TRUE, 0, sizeof(ShLight), light.data()),
                 "writing the SH light", kKernel);
  const std::array<float, FL_KEY_FLOATS> packed_key = key.packed();
  compute::check(queue.enqueueWriteBuffer(key_, CL_TRUE, 0, sizeof(packed_key), packed_key.data()),
                 "writing the key light", kKernel);
  int arg = 0;
  kernel_.setArg(arg++, pixel_triangles);
  kernel_.setArg(arg++, pixel_barycentrics);
  kernel_.setArg(arg++, static_cast<cl_int>(pixels));
  kernel_.setArg(arg++, triangles);
  kernel_.setArg(arg++, positions);
  kernel_.setArg(arg++, normals);
  kernel_.setArg(arg++, albedo);
  kernel_.setArg(arg++, light_);
  kernel_.setArg(arg++, key_);
  // A null buffer argument (OpenCL 1.2 §5.7.2) is the kernel's "lit everywhere".
  if (key_visibility)
    kernel_.setArg(arg++, *key_visibility);
  else
    kernel_.setArg(arg++, sizeof(cl_mem), nullptr);
  kernel_.setArg(arg++, specular);
  kernel_.setArg(arg++, rgb_);
  kernel_.setArg(arg++, mask_);
  // Padded so that the runtime can pick a power-of-two work-group whatever the region's size (a prime
  // pixel count would otherwise force groups of one); the kernel skips the padding.
  const long global = (pixels + kGroupMultiple - 1) / kGroupMultiple * kGroupMultiple;
  cl::Event event;
  compute::check(
      queue.enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(global), cl::NullRange, nullptr, &event),
      "enqueueing the shading", kKernel);
  compute::check(event.wait(), "running the shading", kKernel);
  last_kernel_ms_ = compute::elapsed_ms(event);
  region_ = region;
}

ShadedImage Shader::read() const {
  ShadedImage image;
  image.region = region_;
  const std::size_t pixels = region_.pixel_count();
  image.rgb.resize(3 * pixels);
  image.mask.resize(pixels);
  if (pixels == 0) return image;
  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueReadBuffer(rgb_, CL_TRUE, 0, 3 * pixels * sizeof(float), image.rgb.data()),
                 "reading the shaded colour", kKernel);
  compute::check(queue.enqueueReadBuffer(mask_, CL_TRUE, 0, pixels * sizeof(float), image.mask.data()),
                 "reading the shaded mask", kKernel);
  return image;
}

ShadedImage shade_twin(const VisibilityBuffer& visibility, const std::vector<std::int32_t>& triangles,
                       const std::vector<float>& positions, const std::vector<float>& normals,
                       const std::vector<float>& albedo, const ShLight& light, const KeyLight& key,
                       const std::vector<float>& key_visibility, float specular) {
  check_region(visibility.region);
  check_key_visibility(key, !key_visibility.empty());
  const std::size_t pixels = visibility.region.pixel_count();
  if (visibility.triangle.size() != pixels || visibility.barycentrics.size() != 2 * pixels)
    throw Error(ErrorKind::kValidation, "the visibility buffer's arrays do not match its region")
        .kernel(kKernel);
  if (normals.size() != albedo.size() || positions.size() != albedo.size())
    throw Error(ErrorKind::kValidation, "positions, normals and albedo differ in length").kernel(kKernel);
  if (!key_visibility.empty() && key_visibility.size() != pixels)
    throw Error(ErrorKind::kValidation, "the key visibility holds " + std::to_string(key_visibility.size()) +
                                            " values for the region's " + std::to_string(pixels) + " pixels")
        .kernel(kKernel);
  const std::size_t vertex_count = normals.size() / 3;
  const std::array<float, FL_KEY_FLOATS> packed_key = key.packed();

  ShadedImage image;
  image.region = visibility.region;
  image.rgb.assign(3 * pixels, 0.0f);
  image.mask.assign(pixels, 0.0f);
  for (std::size_t p = 0; p < pixels; ++p) {
    const std::int32_t t = visibility.triangle[p];
    if (t < 0) continue;
    if (3 * static_cast<std::size_t>(t) + 2 >= triangles.size())
      throw Error(ErrorKind::kValidation, "pixel " + std::to_string(p) + " names triangle " +
                                              std::to_string(t) + ", which the triangle list does not have")
          .kernel(kKernel);
    const int vertices[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
    for (int v : vertices)
      if (v < 0 || static_cast<std::size_t>(v) >= vertex_count)
        throw Error(ErrorKind::kValidation, "triangle " + std::to_string(t) + " names vertex " +
                                                std::to_string(v) + " beyond the " +
                                                std::to_string(vertex_count) + " normals")
            .kernel(kKernel);
    fl_shade_sample(vertices, visibility.barycentrics[2 * p], visibility.barycentrics[2 * p + 1],
                    positions.data(), normals.data(), albedo.data(), light[0].data(), packed_key.data(),
                    key_visibility.empty() ? 1.0f : key_visibility[p], specular, &image.rgb[3 * p]);
    image.mask[p] = 1.0f;
  }
  return image;
}

}  // namespace facelab
