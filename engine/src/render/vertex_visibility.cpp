#include "facelab/vertex_visibility.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include "facelab/error.h"
#include "facelab/rig.h"
#include "shared/shading.h"

namespace facelab {
namespace {

const char* const kTranslucentRegions[] = {"eyelashes", "lacrimal_fluid", "eye_blend", "eye_occlusion"};

const char* embree_error_name(RTCError error) {
  switch (error) {
    case RTC_ERROR_NONE: return "RTC_ERROR_NONE";
    case RTC_ERROR_UNKNOWN: return "RTC_ERROR_UNKNOWN";
    case RTC_ERROR_INVALID_ARGUMENT: return "RTC_ERROR_INVALID_ARGUMENT";
    case RTC_ERROR_INVALID_OPERATION: return "RTC_ERROR_INVALID_OPERATION";
    case RTC_ERROR_OUT_OF_MEMORY: return "RTC_ERROR_OUT_OF_MEMORY";
    case RTC_ERROR_UNSUPPORTED_CPU: return "RTC_ERROR_UNSUPPORTED_CPU";
    case RTC_ERROR_CANCELLED: return "RTC_ERROR_CANCELLED";
  }
  return "an unknown Embree error";
}

void check_embree(RTCDevice device, const std::string& what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw Error(ErrorKind::kDevice, "Embree failed " + what + ": " + embree_error_name(error));
}

// What the occlusion filter needs about the ray it is asked about: the vertices whose triangles cannot block it
// (a camera ray's vertex three times, a key ray's triangle corners). Embree hands the filter the context pointer
// given to rtcOccluded1, so the context must be the first member.
struct VertexQuery {
  RTCIntersectContext context;
  unsigned vertices[3];
};

// Rejects hits on triangles that contain a queried vertex: the segment ends just before the vertex (or starts on
// the point's triangle), but those triangles meet it there at grazing angles (profiles) and float error puts the
// hit inside. The geometry's user data is its index buffer (3 vertex ids per primitive).
void skip_own_triangles(const RTCFilterFunctionNArguments* args) {
  const auto* query = reinterpret_cast<const VertexQuery*>(args->context);
  const auto* indices = static_cast<const unsigned*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const unsigned* corner = indices + 3 * RTCHitN_primID(args->hit, args->N, i);
    for (int k = 0; k < 3; ++k)
      if (corner[k] == query->vertices[0] || corner[k] == query->vertices[1] || corner[k] == query->vertices[2])
        args->valid[i] = 0;
  }
}

}  // namespace

std::vector<std::int32_t> opaque_triangles(const Rig& rig) {
  std::vector<std::uint8_t> translucent(rig.triangle_count(), 0);
  for (const char* name : kTranslucentRegions) {
    const auto found = rig.regions.find(name);
    if (found == rig.regions.end()) continue;
    const RigRegion& region = found->second;
    if (region.last_face < region.first_face) continue;
    if (region.first_face < 0 || region.last_face >= rig.face_count)
      throw Error(ErrorKind::kValidation, "region " + std::string(name) + " names faces beyond the rig's " +
                                              std::to_string(rig.face_count))
          .file(rig.source.string())
          .key("regions." + std::string(name) + ".faces");
    std::fill(translucent.begin() + rig.first_triangle[region.first_face],
              translucent.begin() + rig.first_triangle[region.last_face + 1], 1);
  }
  std::vector<std::int32_t> opaque;
  for (int t = 0; t < rig.triangle_count(); ++t)
    if (!translucent[t]) opaque.push_back(t);
  return opaque;
}

struct VertexVisibility::State {
  int vertex_count = 0;
  bool positioned = false;  // update() has run: the scene is committed
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;
  float* vertices = nullptr;  // Embree's vertex buffer (padded for its 16-byte loads)

  ~State() {
    if (geometry) rtcReleaseGeometry(geometry);
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

VertexVisibility::VertexVisibility(const std::vector<std::int32_t>& triangles, int vertex_count,
                                   const std::vector<std::int32_t>& occluders)
    : state_(std::make_unique<State>()) {
  const int triangle_count = static_cast<int>(triangles.size() / 3);
  if (triangles.size() % 3 != 0 || vertex_count < 0)
    throw Error(ErrorKind::kUsage, "a triangle list needs 3 vertex ids per triangle");
  for (std::size_t i = 0; i < triangles.size(); ++i)
    if (triangles[i] < 0 || triangles[i] >= vertex_count)
      throw Error(ErrorKind::kUsage, "triangles[" + std::to_string(i) + "] = " + std::to_string(triangles[i]) +
                                         " is not one of the " + std::to_string(vertex_count) + " vertices");
  for (std::size_t i = 0; i < occluders.size(); ++i)
    if (occluders[i] < 0 || occluders[i] >= triangle_count)
      throw Error(ErrorKind::kUsage, "occluders[" + std::to_string(i) + "] = " + std::to_string(occluders[i]) +
                                         " is not one of the " + std::to_string(triangle_count) + " triangles");

  State& s = *state_;
  s.vertex_count = vertex_count;
  s.device = rtcNewDevice(nullptr);
  if (!s.device)
    throw Error(ErrorKind::kDevice, std::string("Embree could not create a device: ") +
                                        embree_error_name(rtcGetDeviceError(nullptr)));
  s.scene = rtcNewScene(s.device);
  // Dynamic + refit: each frame moves the vertices of a fixed topology, and refitting the boxes of the
  // first build is far cheaper than rebuilding (the tree gets looser only as much as the head deforms).
  rtcSetSceneFlags(s.scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_LOW);
  s.geometry = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(s.geometry, RTC_BUILD_QUALITY_REFIT);
  s.vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      s.geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), std::max(vertex_count, 1)));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      s.geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), occluders.size()));
  check_embree(s.device, "to allocate the occluder mesh");
  for (std::size_t i = 0; i < occluders.size(); ++i)
    for (int k = 0; k < 3; ++k) indices[3 * i + k] = static_cast<unsigned>(triangles[3 * occluders[i] + k]);
  rtcSetGeometryUserData(s.geometry, indices);
  rtcSetGeometryOccludedFilterFunction(s.geometry, skip_own_triangles);
  rtcAttachGeometry(s.scene, s.geometry);
  check_embree(s.device, "to set up the occluder mesh");
}

VertexVisibility::~VertexVisibility() = default;
VertexVisibility::VertexVisibility(VertexVisibility&&) noexcept = default;
VertexVisibility& VertexVisibility::operator=(VertexVisibility&&) noexcept = default;

void VertexVisibility::update(const std::vector<float>& camera_positions) {
  State& s = *state_;
  if (camera_positions.size() != 3 * static_cast<std::size_t>(s.vertex_count))
    throw Error(ErrorKind::kUsage, std::to_string(camera_positions.size()) + " floats of positions for " +
                                       std::to_string(s.vertex_count) + " vertices");
  std::memcpy(s.vertices, camera_positions.data(), camera_positions.size() * sizeof(float));
  rtcUpdateGeometryBuffer(s.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(s.geometry);
  rtcCommitScene(s.scene);
  check_embree(s.device, s.positioned ? "to refit the occluder BVH" : "to build the occluder BVH");
  s.positioned = true;
}

std::vector<std::uint8_t> VertexVisibility::visible(const std::vector<int>& vertices) const {
  const State& s = *state_;
  if (!s.positioned) throw Error(ErrorKind::kUsage, "visibility queried before update() gave positions");
  std::vector<std::uint8_t> result(vertices.size(), 0);
  VertexQuery query;
  rtcInitIntersectContext(&query.context);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= s.vertex_count)
      throw Error(ErrorKind::kUsage, "vertices[" + std::to_string(i) + "] = " + std::to_string(v) +
                                         " is not one of the " + std::to_string(s.vertex_count) + " vertices");
    query.vertices[0] = query.vertices[1] = query.vertices[2] = static_cast<unsigned>(v);
    // Direction = the vertex itself, unnormalised, so that t is relative to the camera–vertex distance.
    RTCRay ray{};
    ray.dir_x = s.vertices[3 * v];
    ray.dir_y = s.vertices[3 * v + 1];
    ray.dir_z = s.vertices[3 * v + 2];
    ray.tnear = 0.0f;
    ray.tfar = kVisibilityRayEnd;
    ray.mask = ~0u;
    rtcOccluded1(s.scene, &query.context, &ray);
    // rtcOccluded1 sets tfar to −∞ when something blocks the segment.
    result[i] = ray.tfar >= 0.0f ? 1 : 0;
  }
  return result;
}

std::vector<float> VertexVisibility::key_visibility(const std::vector<float>& points,
                                                   const std::vector<std::int32_t>& corners,
                                                   const std::array<float, 3>& direction) const {
  const State& s = *state_;
  if (!s.positioned) throw Error(ErrorKind::kUsage, "key visibility queried before update() gave positions");
  if (points.size() % 3 != 0 || corners.size() != points.size())
    throw Error(ErrorKind::kUsage, "key visibility needs 3 floats and 3 corner ids per point (" +
                                       std::to_string(points.size()) + " floats, " + std::to_string(corners.size()) +
                                       " ids)");
  const std::size_t count = points.size() / 3;
  std::vector<float> result(count, 0.0f);
  VertexQuery query;
  rtcInitIntersectContext(&query.context);
  for (std::size_t i = 0; i < count; ++i) {
    for (int k = 0; k < 3; ++k) {
      const std::int32_t v = corners[3 * i + k];
      if (v < 0 || v >= s.vertex_count)
        throw Error(ErrorKind::kUsage, "corners[" + std::to_string(3 * i + k) + "] = " + std::to_string(v) +
                                           " is not one of the " + std::to_string(s.vertex_count) + " vertices");
      query.vertices[k] = static_cast<unsigned>(v);
    }
    RTCRay ray{};
    ray.org_x = points[3 * i];
    ray.org_y = points[3 * i + 1];
    ray.org_z = points[3 * i + 2];
    ray.dir_x = direction[0];
    ray.dir_y = direction[1];
    ray.dir_z = direction[2];
    ray.tnear = 0.0f;
    ray.tfar = std::numeric_limits<float>::infinity();
    ray.mask = ~0u;
    rtcOccluded1(s.scene, &query.context, &ray);
    result[i] = ray.tfar >= 0.0f ? 1.0f : 0.0f;
  }
  return result;
}

std::vector<float> VertexVisibility::key_visibility(const std::vector<float>& camera_positions,
                                                   const std::vector<std::int32_t>& triangles,
                                                   const std::vector<std::int32_t>& sample_triangles,
                                                   const std::vector<float>& barycentrics,
                                                   const std::array<float, 3>& direction) const {
  if (barycentrics.size() != 2 * sample_triangles.size())
    throw Error(ErrorKind::kUsage, "key visibility needs 2 barycentrics per sample");
  std::vector<float> points;
  std::vector<std::int32_t> corners;
  std::vector<std::size_t> on_surface;
  for (std::size_t i = 0; i < sample_triangles.size(); ++i) {
    const std::int32_t t = sample_triangles[i];
    if (t < 0) continue;
    if (3 * std::size_t(t) + 2 >= triangles.size())
      throw Error(ErrorKind::kUsage, "sample " + std::to_string(i) + " names triangle " + std::to_string(t) +
                                         ", which the triangle list does not have");
    const int vertices[3] = {triangles[3 * t], triangles[3 * t + 1], triangles[3 * t + 2]};
    float w[3], x[3];
    fl_barycentric_weights(barycentrics[2 * i], barycentrics[2 * i + 1], w);
    fl_interpolate3(camera_positions.data(), vertices, w, x);
    points.insert(points.end(), x, x + 3);
    corners.insert(corners.end(), vertices, vertices + 3);
    on_surface.push_back(i);
  }
  const std::vector<float> lit = key_visibility(points, corners, direction);
  std::vector<float> result(sample_triangles.size(), 1.0f);
  for (std::size_t k = 0; k < on_surface.size(); ++k) result[on_surface[k]] = lit[k];
  return result;
}

std::vector<std::uint8_t> visible_by_normal(const std::vector<float>& camera_positions,
                                            const std::vector<float>& camera_normals,
                                            const std::vector<int>& vertices) {
  if (camera_positions.size() != camera_normals.size() || camera_positions.size() % 3 != 0)
    throw Error(ErrorKind::kUsage, "positions and normals need 3 floats per vertex each");
  const int vertex_count = static_cast<int>(camera_positions.size() / 3);
  std::vector<std::uint8_t> result(vertices.size(), 0);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= vertex_count)
      throw Error(ErrorKind::kUsage, "vertices[" + std::to_string(i) + "] = " + std::to_string(v) +
                                         " is not one of the " + std::to_string(vertex_count) + " vertices");
    const float* x = &camera_positions[3 * v];
    const float* n = &camera_normals[3 * v];
    result[i] = n[0] * x[0] + n[1] * x[1] + n[2] * x[2] < 0.0f ? 1 : 0;
  }
  return result;
}

}  // namespace facelab
