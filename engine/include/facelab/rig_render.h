// One rig rendered with the image model of DESIGN.md §5 on the device (rig evaluation → normals →
// rasterisation of the opaque triangles over the rig's region of the plate → the key light's cast shadows by
// Embree rays from each covered pixel's surface point → SH and key shading): the pipeline that synthetic shots and
// review renders share. Also the per-vertex albedo file of solutions (docs/formats.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "facelab/camera.h"
#include "facelab/compute.h"
#include "facelab/key_light.h"
#include "facelab/plates.h"
#include "facelab/rig.h"
#include "facelab/rig_eval.h"
#include "facelab/shading.h"
#include "facelab/vertex_visibility.h"
#include "facelab/visibility_buffer.h"

namespace facelab {

class RigRenderer {
 public:
  // albedo: linear RGB, 3 floats per rig vertex (Error(kUsage) otherwise). The rig is copied to the device:
  // it need not outlive the renderer. Renders the triangles of
  // opaque_triangles(rig): no eyelashes or translucent eye cards, which the image model cannot represent.
  RigRenderer(compute::Context& context, const Rig& rig, int identity_modes, const std::vector<float>& albedo);
  ~RigRenderer();

  // Evaluates, rasterises and shades one frame, waiting for the device; the region is the bounding box of
  // the rendered vertices' projections (grown by one pixel, clipped to the plate), empty when the rig is
  // off the plate. specular: the actor's scale of the image model's specular lobe (facelab/shading.h). key: the key
  // light (default: none). While it is on, each covered pixel's surface point (interpolated as the shading
  // interpolates it) casts a ray toward it on the deformed opaque mesh, so that the head shadows itself (the nose
  // on the cheek); off, no ray is cast and every pixel is lit.
  void render(const RigCoefficients& coefficients, const Pose& pose, const Intrinsics& camera, const ShLight& light,
              float specular, const KeyLight& key = KeyLight{});

  // Host copies of the last render: every rig vertex evaluated; the visibility buffer and the shading over
  // the same region (visibility().region == shaded().region).
  const RigEvaluation& evaluation() const { return evaluation_; }
  const VisibilityBuffer& visibility() const { return visibility_; }
  const ShadedImage& shaded() const { return shaded_; }
  const std::vector<std::int32_t>& triangle_ids() const { return triangle_ids_; }
  // The last render's visibility toward its key per pixel of the region (1 lit, 0 in a cast shadow; 1 where no
  // triangle covers the pixel); empty when the key was off.
  const std::vector<float>& key_visibility() const { return key_visibility_; }

 private:
  struct Device;

  std::vector<std::int32_t> triangles_;     // the rig's, 3 vertex ids per triangle
  std::vector<std::int32_t> triangle_ids_;
  std::vector<int> rendered_vertices_;  // the vertices of triangle_ids_, for the region
  std::unique_ptr<Device> device_;
  VertexVisibility key_occluders_;  // the opaque triangles, refit to each render's positions
  RigEvaluation evaluation_;
  VisibilityBuffer visibility_;
  ShadedImage shaded_;
  std::vector<float> key_visibility_;
};

// Replaces the pixels of `plate` that `shaded` covers (mask 1) by the shaded colour: the hard-edged
// composite of synthetic plates (no antialiasing, so a re-render reproduces a plate exactly).
void composite(const ShadedImage& shaded, Image& plate);

// Per-vertex albedo as a float32 linear RGB EXR (docs/formats.md "Per-vertex albedo"): vertex i is pixel
// (i mod 256, i div 256); unused pixels of the last row are 0; the vertex count is the attribute
// "facelab:vertex_count". Written atomically. Errors: Error(kIo) naming the path.
void write_vertex_albedo(const std::filesystem::path& path, const std::vector<float>& albedo);
// Reads it back; a file that is not such an image or holds another vertex count than `vertex_count` is
// Error(kFormat / kValidation) naming the file.
std::vector<float> read_vertex_albedo(const std::filesystem::path& path, int vertex_count);
constexpr int kVertexAlbedoWidth = 256;

}  // namespace facelab
