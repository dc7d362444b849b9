#include <Eigen/Core>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <unordered_map>

#include "facelab/damped_step.h"
#include "facelab/device_rig.h"
#include "facelab/error.h"
#include "facelab/gradient_check.h"
#include "facelab/linearize.h"
#include "facelab/log.h"
#include "facelab/loss_term.h"
#include "facelab/plugin/loss.h"
#include "facelab/shot.h"
#include "facelab/solve.h"

namespace facelab {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

constexpr double kInf = std::numeric_limits<double>::infinity();
// The box of the key light's direction steps per LM step (key_tangents: about radians).
constexpr double kKeyStep = 0.5;

// The directions a key light is first tried from: a Fibonacci spiral over the sphere, kept where z ≤ 0.3, the
// camera's side and a little behind the face (a key behind it lights the face's edge only, which the SH light
// already makes).
std::vector<std::array<float, 3>> key_candidates() {
  constexpr int kSpiral = 64;
  std::vector<std::array<float, 3>> out;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSpiral; ++i) {
    const double z = 1.0 - (i + 0.5) * 2.0 / kSpiral, r = std::sqrt(1.0 - z * z), phi = golden * i;
    if (z <= 0.3) out.push_back({float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)});
  }
  return out;
}

// The plate at pyramid level l: 2×2 box averages, level by level (DESIGN.md §4: size ⌈W/2ˡ⌉ × ⌈H/2ˡ⌉, a
// missing last column or row repeats the edge).
Image downsample(const Image& in) {
  Image out;
  out.width = (in.width + 1) / 2;
  out.height = (in.height + 1) / 2;
  out.rgb.assign(std::size_t(out.width) * out.height * 3, 0.0f);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float sum = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            sum += in.pixel(std::min(2 * x + dx, in.width - 1), std::min(2 * y + dy, in.height - 1))[c];
        out.pixel(x, y)[c] = 0.25f * sum;
      }
  return out;
}

std::vector<float> downsample_depth(const std::vector<float>& in, int width, int height) {
  const int w = (width + 1) / 2, h = (height + 1) / 2;
  std::vector<float> out(std::size_t(w) * h, std::numeric_limits<float>::infinity());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float& o = out[std::size_t(y / 2) * w + x / 2];
      o = std::min(o, in[std::size_t(y) * width + x]);
    }
  return out;
}

// One frame of a problem: where its blocks sit in the columns, and what is frozen for one linearisation.
struct FrameSlot {
  int index = 0;  // into the state's frames
  int pose = -1, weights = -1, light = -1;  // first column of each block, −1: frozen
  SurfaceSamples samples;
  PlateWindow window;
  PixelRegion window_region;  // the window's, kept while the samples' region stays inside it
  double weight_scale = 1;
  long generation = -1;  // which draw of samples this is (the kernels reload a slot only when it changed)
  std::vector<LandmarkInitializer::PointModel> points;
};

struct Problem {
  std::vector<FrameSlot> frames;
  std::vector<int> context;  // frozen neighbours (state indices) that host terms may read
  StageBlocks blocks;
  bool shared_light = true;  // the light block is the actor's shared light (else one per frame)
  bool temporal = false;     // host terms include `temporal`
  int level = 0;
  Intrinsics camera;
  int shared_light_column = -1, identity_column = -1, specular_column = -1, columns = 0;
};

struct Linearization {
  Eigen::MatrixXd hessian;
  Eigen::VectorXd gradient;
  double cost = 0;
  std::vector<float> albedo;  // 6 per vertex, summed over the frames
};

}  // namespace

struct ActorSolver::Impl {
  Impl(compute::Context& c, const PluginHost& plugins, const SolvePolicy& p, ActorInputs i)
      : context(c), policy(p), in(std::move(i)), rig(*in.rig), modes(in.solve_identity ? rig.solve_identity_modes() : rig.identity_count()),
        coupling(WeightCoupling::of(rig.expression_names)), device(c, rig, modes) {
    for (auto it = policy.terms.begin(); it != policy.terms.end(); ++it) {
      auto term = std::make_unique<LossTerm>(plugins, it.key(), it.value(), "", "solve.terms." + it.key());
      if (term->device()) {
        kernels.push_back(std::make_unique<DeviceTermKernel>(context, *term));
        device_terms.push_back(std::move(term));
      } else {
        host_terms.push_back(std::move(term));
      }
    }
    if (device_terms.empty()) log::warning("solve: the policy has no device (image) term; only sparse terms fit");
    build_albedo_neighbourhoods();
    for (const char* name : {"photometric"})
      if (plugins_have(plugins, name)) {
        rms_term = std::make_unique<LossTerm>(plugins, name, json::Value::object());
        rms_kernel = std::make_unique<DeviceTermKernel>(context, *rms_term);
      }
  }

  static bool plugins_have(const PluginHost& plugins, const std::string& name) {
    for (const auto& t : plugins.loss_terms())
      if (t.name == name) return true;
    return false;
  }

  // Face-region vertices, their mesh neighbours and their mirror (−x, y, z) vertex, for the albedo priors.
  void build_albedo_neighbourhoods() {
    const RigRegion& face = rig.region("face");
    std::vector<std::uint8_t> in_face(rig.vertex_count, 0);
    for (int t = rig.first_triangle[face.first_face]; t < rig.first_triangle[face.last_face + 1]; ++t)
      for (int k = 0; k < 3; ++k) in_face[rig.triangles[3 * t + k]] = 1;
    neighbours.assign(rig.vertex_count, {});
    for (int t = rig.first_triangle[face.first_face]; t < rig.first_triangle[face.last_face + 1]; ++t)
      for (int k = 0; k < 3; ++k) {
        const int a = rig.triangles[3 * t + k], b = rig.triangles[3 * t + (k + 1) % 3];
        neighbours[a].push_back(b);
        neighbours[b].push_back(a);
      }
    for (auto& n : neighbours) {
      std::sort(n.begin(), n.end());
      n.erase(std::unique(n.begin(), n.end()), n.end());
    }
    // Mirror by a spatial hash of 0.5 rig units.
    const double cell = 0.5;
    auto key = [cell](double x, double y, double z) {
      const long i = long(std::floor(x / cell)), j = long(std::floor(y / cell)), k = long(std::floor(z / cell));
      return (i * 73856093) ^ (j * 19349663) ^ (k * 83492791);
    };
    std::unordered_map<long, std::vector<int>> grid;
    for (int v = 0; v < rig.vertex_count; ++v)
      if (in_face[v]) {
        face_vertices.push_back(v);
        grid[key(rig.neutral[3 * v], rig.neutral[3 * v + 1], rig.neutral[3 * v + 2])].push_back(v);
      }
    mirror.assign(rig.vertex_count, -1);
    for (int v : face_vertices) {
      const double x = -rig.neutral[3 * v], y = rig.neutral[3 * v + 1], z = rig.neutral[3 * v + 2];
      double best = 0.25 * cell * cell;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = grid.find(key(x + dx * cell, y + dy * cell, z + dz * cell));
            if (it == grid.end()) continue;
            for (int u : it->second) {
              const double ex = rig.neutral[3 * u] - x, ey = rig.neutral[3 * u + 1] - y, ez = rig.neutral[3 * u + 2] - z;
              const double d = ex * ex + ey * ey + ez * ez;
              if (d < best) {
                best = d;
                mirror[v] = u;
              }
            }
          }
    }
  }

  const Image& plate_level(int frame, int level) {
    const auto key = std::make_pair(frame, level);
    if (auto it = plates.find(key); it != plates.end()) return it->second;
    // Past 24 plates the other frames' are dropped, never this frame's: a caller holds two levels of one frame at
    // once (a coarse level's face view reads the full-size plate beside it), and a map keeps the nodes it keeps.
    if (plates.size() > 24)
      for (auto it = plates.begin(); it != plates.end();) it = it->first.first == frame ? std::next(it) : plates.erase(it);
    Image image = level == 0 ? in.plate(frame) : downsample(plate_level(frame, level - 1));
    if (image.width != in.camera.pyramid_level(level).width || image.height != in.camera.pyramid_level(level).height)
      throw Error(ErrorKind::kValidation, "the plate is " + std::to_string(image.width) + "×" +
                                              std::to_string(image.height) + "; the camera is " +
                                              std::to_string(in.camera.width) + "×" + std::to_string(in.camera.height))
          .frame(frame);
    return plates.emplace(key, std::move(image)).first->second;
  }

  // The other actors' depth (full size, in.occluders) at pyramid level `level`.
  std::vector<float> occluders_at(std::vector<float> depth, int level) const {
    int w = in.camera.width, h = in.camera.height;
    for (int l = 0; l < level; ++l) {
      depth = downsample_depth(depth, w, h);
      w = (w + 1) / 2;
      h = (h + 1) / 2;
    }
    return depth;
  }

  RigCoefficients coefficients(const ActorState& state, int index) const {
    RigCoefficients c;
    c.expressions.assign(state.frames[index].weights.begin(), state.frames[index].weights.end());
    c.identity.assign(state.identity.begin(), state.identity.end());
    return c;
  }

  const ShLight& light_of(const Problem& p, const ActorState& state, int index) const {
    return p.shared_light ? state.light : state.frames[index].light;
  }
  const KeyLight& key_of(const Problem& p, const ActorState& state, int index) const {
    return p.shared_light ? state.key : state.frames[index].key;
  }
  // The light block's columns: the SH light's 27, then the key light's (radiance, direction steps) when the
  // policy has one.
  int light_columns() const { return 27 + (policy.key_light ? kKeyColumns : 0); }

  // The light block's parameters at `light` and `key`: the direction's steps are 0 at the current direction.
  void gather_light(const ShLight& light, const KeyLight& key, double* x) const {
    for (int k = 0; k < 27; ++k) x[k] = light[k / 3][k % 3];
    if (!policy.key_light) return;
    for (int c = 0; c < 3; ++c) x[27 + c] = key.radiance[c];
    x[30] = x[31] = 0;
  }
  // And back: the direction moved by its steps along key_tangents of the direction it had (the state's, which the
  // parameters were gathered at).
  void scatter_light(const double* x, ShLight& light, KeyLight& key) const {
    for (int k = 0; k < 27; ++k) light[k / 3][k % 3] = static_cast<float>(x[k]);
    if (!policy.key_light) return;
    for (int c = 0; c < 3; ++c) key.radiance[c] = static_cast<float>(x[27 + c]);
    const auto t = key_tangents(key.direction);
    std::array<float, 3> moved;
    for (int c = 0; c < 3; ++c) moved[c] = static_cast<float>(key.direction[c] + x[30] * t[0][c] + x[31] * t[1][c]);
    key.direction = normalised_direction(moved, "the key light's direction");
  }

  Problem make_problem(const std::vector<int>& indices, const StageBlocks& blocks, bool shared_light, int level,
                       bool temporal, std::vector<int> context = {}) const {
    Problem p;
    p.blocks = blocks;
    p.shared_light = shared_light;
    p.level = level;
    p.temporal = temporal;
    p.camera = in.camera.pyramid_level(level);
    p.context = std::move(context);
    int column = 0;
    const int expressions = rig.expression_count();
    for (int index : indices) {
      FrameSlot slot;
      slot.index = index;
      if (blocks.pose) slot.pose = column, column += 6;
      if (blocks.weights) slot.weights = column, column += expressions;
      if (blocks.light && !shared_light) slot.light = column, column += light_columns();
      p.frames.push_back(std::move(slot));
    }
    if (blocks.light && shared_light) p.shared_light_column = column, column += light_columns();
    if (blocks.identity && in.solve_identity) p.identity_column = column, column += modes;
    if (blocks.specular) p.specular_column = column, column += 1;
    p.columns = column;
    return p;
  }

  std::vector<double> gather(const Problem& p, const ActorState& state) const {
    std::vector<double> x(p.columns);
    for (const FrameSlot& s : p.frames) {
      const ActorFrame& f = state.frames[s.index];
      if (s.pose >= 0)
        for (int k = 0; k < 3; ++k) x[s.pose + k] = f.pose.rotation[k], x[s.pose + 3 + k] = f.pose.translation[k];
      if (s.weights >= 0) {
        const std::vector<double> params = coupling.parameters(f.weights);
        std::copy(params.begin(), params.end(), x.begin() + s.weights);
      }
      if (s.light >= 0) gather_light(f.light, f.key, &x[s.light]);
    }
    if (p.shared_light_column >= 0) gather_light(state.light, state.key, &x[p.shared_light_column]);
    if (p.identity_column >= 0) std::copy(state.identity.begin(), state.identity.end(), x.begin() + p.identity_column);
    if (p.specular_column >= 0) x[p.specular_column] = state.specular;
    return x;
  }

  void scatter(const Problem& p, const std::vector<double>& x, ActorState& state) const {
    for (const FrameSlot& s : p.frames) {
      ActorFrame& f = state.frames[s.index];
      if (s.pose >= 0)
        for (int k = 0; k < 3; ++k) f.pose.rotation[k] = x[s.pose + k], f.pose.translation[k] = x[s.pose + 3 + k];
      if (s.weights >= 0)
        f.weights = coupling.weights(std::vector<double>(x.begin() + s.weights, x.begin() + s.weights + rig.expression_count()));
      if (s.light >= 0) scatter_light(&x[s.light], f.light, f.key);
    }
    if (p.shared_light_column >= 0) scatter_light(&x[p.shared_light_column], state.light, state.key);
    if (p.identity_column >= 0)
      std::copy(x.begin() + p.identity_column, x.begin() + p.identity_column + modes, state.identity.begin());
    if (p.specular_column >= 0) state.specular = x[p.specular_column];
  }

  void bounds(const Problem& p, std::vector<double>& lo, std::vector<double>& hi) const {
    lo.assign(p.columns, -kInf);
    hi.assign(p.columns, kInf);
    for (const FrameSlot& s : p.frames)
      if (s.weights >= 0)
        for (int j = 0; j < rig.expression_count(); ++j) lo[s.weights + j] = 0, hi[s.weights + j] = 1;
    if (p.specular_column >= 0) lo[p.specular_column] = 0, hi[p.specular_column] = kMaxSpecular;
    // The key's radiance is a light's: never negative. Its direction moves by at most 0.5 rad-ish per step, so
    // that one step cannot swing it past the face, where its shadows (frozen per linearisation) say nothing.
    auto key_box = [&](int light) {
      if (light < 0 || !policy.key_light) return;
      for (int c = 0; c < 3; ++c) lo[light + 27 + c] = 0;
      for (int k = 0; k < 2; ++k) lo[light + 30 + k] = -kKeyStep, hi[light + 30 + k] = kKeyStep;
    };
    for (const FrameSlot& s : p.frames) key_box(s.light);
    key_box(p.shared_light_column);
  }

  FrameColumns local_layout(const Problem& p, const FrameSlot& s) const {
    FrameColumns c;
    c.pose = s.pose >= 0;
    c.weights = s.weights >= 0;
    c.light = s.light >= 0 || p.shared_light_column >= 0;
    c.key = c.light && policy.key_light;
    c.identity = p.identity_column >= 0;
    c.specular = p.specular_column >= 0;
    c.expression_count = rig.expression_count();
    c.identity_modes = modes;
    return c;
  }

  // Local kernel columns → the problem's columns.
  std::vector<int> local_to_global(const Problem& p, const FrameSlot& s) const {
    std::vector<int> map;
    for (int k = 0; k < 6 && s.pose >= 0; ++k) map.push_back(s.pose + k);
    for (int k = 0; k < rig.expression_count() && s.weights >= 0; ++k) map.push_back(s.weights + k);
    const int light = s.light >= 0 ? s.light : p.shared_light_column;
    for (int k = 0; k < light_columns() && light >= 0; ++k) map.push_back(light + k);
    for (int k = 0; k < modes && p.identity_column >= 0; ++k) map.push_back(p.identity_column + k);
    if (p.specular_column >= 0) map.push_back(p.specular_column);
    return map;
  }

  // Evaluates the rig for one slot (at the problem's level) and, when `draw`, freezes new samples for it.
  void prepare_frame(Problem& p, FrameSlot& s, const ActorState& state, bool draw) {
    const ActorFrame& f = state.frames[s.index];
    const auto start = Clock::now();
    device.evaluate(coefficients(state, s.index), f.pose, p.camera);
    if (draw) {
      // The other actors are rendered once per draw: the samples take their depth at this level, a coarse
      // level's face view at full size.
      std::vector<float> full_occluders, occluders;
      if (in.occluders) full_occluders = in.occluders(f.frame), occluders = occluders_at(full_occluders, p.level);
      s.samples = device.draw_samples(p.camera, policy.max_samples, in.occluders ? &occluders : nullptr);
      if (policy.key_light) device.set_key_visibility(s.samples, key_of(p, state, s.index).direction);
      const PixelRegion wanted = device.sample_window(p.camera, 8);
      const PixelRegion& held = s.window_region;
      const int step = 1 << p.level;
      const PixelRegion full{wanted.x0 * step, wanted.y0 * step, std::min(wanted.x1 * step, in.camera.width),
                             std::min(wanted.y1 * step, in.camera.height)};
      if (p.level > 0 && wanted.pixel_count() > 0 && full.pixel_count() <= policy.face_levels_max_pixels) {
        // The face's own view of this level changes with every draw, so it is never kept.
        Image pixels = face_level_window(plate_level(f.frame, p.level), plate_level(f.frame, 0), p.level, wanted,
                                         device.coverage(in.camera, full, in.occluders ? &full_occluders : nullptr),
                                         full);
        s.window = make_plate_window(pixels, PixelRegion{0, 0, pixels.width, pixels.height});
        s.window.x0 = std::max(0, wanted.x0);
        s.window.y0 = std::max(0, wanted.y0);
        s.window_region = PixelRegion{};
      } else if (wanted.pixel_count() <= 0 || wanted.x0 < held.x0 || wanted.y0 < held.y0 || wanted.x1 > held.x1 ||
                 wanted.y1 > held.y1) {
        // Grown to a grid of kWindowGrid pixels, so that the next draws of this frame, whose region moves with
        // the face by a few pixels, keep it rather than prefilter the plate again.
        constexpr int kWindowGrid = 32;
        PixelRegion grown;
        grown.x0 = std::max(0, wanted.x0 / kWindowGrid * kWindowGrid);
        grown.y0 = std::max(0, wanted.y0 / kWindowGrid * kWindowGrid);
        grown.x1 = std::min(p.camera.width, (wanted.x1 + kWindowGrid - 1) / kWindowGrid * kWindowGrid);
        grown.y1 = std::min(p.camera.height, (wanted.y1 + kWindowGrid - 1) / kWindowGrid * kWindowGrid);
        s.window = make_plate_window(plate_level(f.frame, p.level), grown);
        s.window_region = grown;
      }
      s.weight_scale = 1000.0 / std::max(1, 3 * s.samples.count());
      s.generation = ++draws;
      if (in.landmarks && s.index < static_cast<int>(in.observations.size()))
        s.points = in.landmarks->point_models(f.pose, f.weights);
    }
    if (draw) timings.render_ms += ms_since(start);  // else the cost evaluation's, counted in cost_ms
  }

  // Uploads a slot's frozen samples and plate window into a kernel, unless it holds them already: a one-frame
  // problem's cost evaluations then reuse what its linearisation loaded (the gather lists are built on upload).
  void load_samples(DeviceTermKernel& kernel, const FrameSlot& s, int level) {
    long& loaded = loaded_generation[&kernel];
    if (loaded == s.generation) return;
    loaded = s.generation;
    kernel.set_samples(s.samples, rig.triangles, rig.vertex_count);
    kernel.set_plate(s.window);
    kernel.set_weight_scale(s.weight_scale, level);
  }

  // ---- host terms: the problem as plugin/loss.h shows it ----
  struct HostView {
    Impl* impl = nullptr;
    const Problem* problem = nullptr;
    const ActorState* state = nullptr;
    std::vector<facelab_block> blocks;
    std::vector<std::vector<double>> values;
    std::vector<const char*> names;
    std::vector<std::int32_t> mouth_close_of;
    facelab_problem view{};
  };

  static int landmarks_service(void* context, int32_t frame, facelab_landmark_point* points, double* jacobian,
                               uint32_t capacity) {
    auto* hv = static_cast<HostView*>(context);
    return hv->impl->landmark_points(*hv, frame, points, jacobian, capacity);
  }

  static int weights_service(void* context, int32_t frame, double* weights) {
    auto* hv = static_cast<HostView*>(context);
    for (const ActorFrame& f : hv->state->frames)
      if (f.frame == frame) {
        std::copy(f.weights.begin(), f.weights.end(), weights);
        return FACELAB_OK;
      }
    return FACELAB_BAD_ARGUMENT;
  }

  // The key block's values as host terms see them: the parameters at the linearisation point.
  static std::vector<double> key_values(const KeyLight& key) {
    return {key.radiance[0], key.radiance[1], key.radiance[2], 0.0, 0.0};
  }

  void build_view(HostView& hv, const Problem& p, const ActorState& state) {
    hv.impl = this;
    hv.problem = &p;
    hv.state = &state;
    hv.blocks.clear();
    hv.values.clear();
    hv.values.reserve(4 * (p.frames.size() + p.context.size()) + 2);
    auto add = [&](uint32_t kind, int frame, std::vector<double> values, int column) {
      hv.values.push_back(std::move(values));
      hv.blocks.push_back({kind, frame, static_cast<uint32_t>(hv.values.back().size()), column, nullptr});
    };
    std::vector<std::pair<int, const FrameSlot*>> frames;
    for (const FrameSlot& s : p.frames) frames.push_back({s.index, &s});
    for (int c : p.context) frames.push_back({c, nullptr});
    std::sort(frames.begin(), frames.end(), [](auto& a, auto& b) { return a.first < b.first; });
    for (auto [index, slot] : frames) {
      const ActorFrame& f = state.frames[index];
      std::vector<double> pose{f.pose.rotation[0], f.pose.rotation[1], f.pose.rotation[2],
                               f.pose.translation[0], f.pose.translation[1], f.pose.translation[2]};
      add(FACELAB_BLOCK_POSE, f.frame, pose, slot ? slot->pose : -1);
      add(FACELAB_BLOCK_WEIGHTS, f.frame, coupling.parameters(f.weights), slot ? slot->weights : -1);
      if (!p.shared_light) {
        std::vector<double> light(27);
        for (int k = 0; k < 27; ++k) light[k] = f.light[k / 3][k % 3];
        add(FACELAB_BLOCK_LIGHT, f.frame, light, slot ? slot->light : -1);
        if (policy.key_light)
          add(FACELAB_BLOCK_KEY, f.frame, key_values(f.key), slot && slot->light >= 0 ? slot->light + 27 : -1);
      }
    }
    std::vector<double> light(27);
    for (int k = 0; k < 27; ++k) light[k] = state.light[k / 3][k % 3];
    add(FACELAB_BLOCK_LIGHT, -1, light, p.shared_light_column);
    if (policy.key_light)
      add(FACELAB_BLOCK_KEY, -1, key_values(state.key), p.shared_light_column >= 0 ? p.shared_light_column + 27 : -1);
    add(FACELAB_BLOCK_IDENTITY, -1, state.identity, p.identity_column);
    add(FACELAB_BLOCK_SPECULAR, -1, {state.specular}, p.specular_column);
    for (std::size_t i = 0; i < hv.blocks.size(); ++i) hv.blocks[i].values = hv.values[i].data();
    hv.names.clear();
    for (const auto& n : rig.expression_names) hv.names.push_back(n.c_str());
    hv.mouth_close_of.assign(rig.expression_count(), -1);
    if (coupling.mouth_close >= 0) hv.mouth_close_of[coupling.mouth_close] = coupling.jaw_open;
    hv.view.struct_size = sizeof(facelab_problem);
    hv.view.column_count = static_cast<uint32_t>(p.columns);
    hv.view.block_count = static_cast<uint32_t>(hv.blocks.size());
    hv.view.blocks = hv.blocks.data();
    hv.view.expression_count = static_cast<uint32_t>(rig.expression_count());
    hv.view.expressions = hv.names.data();
    hv.view.mouth_close_of = hv.mouth_close_of.data();
    hv.view.identity_modes = static_cast<uint32_t>(modes);
    hv.view.identity_stddev = rig.identity_weight_stddev;
    hv.view.context = &hv;
    hv.view.landmarks = landmarks_service;
    hv.view.weight_values = weights_service;
  }

  int landmark_points(HostView& hv, int frame, facelab_landmark_point* out, double* jacobian, uint32_t capacity) {
    const Problem& p = *hv.problem;
    const ActorState& state = *hv.state;
    int index = -1;
    const FrameSlot* slot = nullptr;
    for (const FrameSlot& s : p.frames)
      if (state.frames[s.index].frame == frame) index = s.index, slot = &s;
    for (int c : p.context)
      if (state.frames[c].frame == frame) index = c;
    if (index < 0 || !in.landmarks || index >= static_cast<int>(in.observations.size())) return 0;
    const ActorFrame& f = state.frames[index];
    const LandmarkObservation& obs = in.observations[index];
    if (obs.points.empty()) return 0;
    std::vector<LandmarkInitializer::PointModel> computed;
    const auto* models = slot && !slot->points.empty() ? &slot->points : nullptr;
    if (!models) {
      computed = in.landmarks->point_models(f.pose, f.weights);
      models = &computed;
    }
    const int count = static_cast<int>(models->size());
    if (static_cast<uint32_t>(count) > capacity) return FACELAB_TRUNCATED;
    const Mat3 m = f.pose.matrix();
    const Mat3 jl = left_jacobian_so3(f.pose.rotation);
    const Intrinsics& camera = in.camera;  // landmarks are in full-resolution pixels
    const std::vector<double> params = coupling.parameters(f.weights);
    const bool iris_layout = obs.points.size() / 2 == 478;
    for (int i = 0; i < count; ++i) {
      const auto& model = (*models)[i];
      Vec3 x = model.neutral;
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < modes && k < static_cast<int>(state.identity.size()); ++k)
          x[c] += model.identity[3 * k + c] * state.identity[k];
        for (int e = 0; e < rig.expression_count(); ++e) x[c] += model.expressions[3 * e + c] * f.weights[e];
      }
      Vec3 xc = f.pose.translation;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) xc[r] += m[r][c] * x[c];
      facelab_landmark_point& pt = out[i];
      const auto uv = project(camera, xc);
      pt.model[0] = uv[0];
      pt.model[1] = uv[1];
      pt.observed[0] = obs.points[2 * i];
      pt.observed[1] = obs.points[2 * i + 1];
      pt.confidence = std::isfinite(pt.observed[0]) && std::isfinite(pt.observed[1]) ? obs.confidence[i] : 0.0;
      pt.visible = model.visible ? 1 : 0;
      pt.group = iris_layout && i >= 468 ? 2 : 0;
      if (!jacobian) continue;
      double* row_u = jacobian + std::size_t(2 * i) * p.columns;
      double* row_v = row_u + p.columns;
      const auto jp = project_jacobian(camera, xc);
      auto put = [&](int column, const Vec3& dx) {  // dx: ∂X_cam along the column
        row_u[column] += jp[0][0] * dx[0] + jp[0][1] * dx[1] + jp[0][2] * dx[2];
        row_v[column] += jp[1][0] * dx[0] + jp[1][1] * dx[1] + jp[1][2] * dx[2];
      };
      auto rotate = [&](const Vec3& d) {
        Vec3 o{0, 0, 0};
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) o[r] += m[r][c] * d[c];
        return o;
      };
      if (slot && slot->pose >= 0) {
        const Vec3 q{xc[0] - f.pose.translation[0], xc[1] - f.pose.translation[1], xc[2] - f.pose.translation[2]};
        for (int k = 0; k < 3; ++k) {
          // −[q]× J_l e_k
          const Vec3 a{jl[0][k], jl[1][k], jl[2][k]};
          put(slot->pose + k, Vec3{-(q[1] * a[2] - q[2] * a[1]), -(q[2] * a[0] - q[0] * a[2]), -(q[0] * a[1] - q[1] * a[0])});
          Vec3 e{0, 0, 0};
          e[k] = 1;
          put(slot->pose + 3 + k, e);
        }
      }
      if (slot && slot->weights >= 0)
        for (int j = 0; j < rig.expression_count(); ++j) {
          Vec3 d{model.expressions[3 * j], model.expressions[3 * j + 1], model.expressions[3 * j + 2]};
          if (j == coupling.jaw_open) {
            const int mc = coupling.mouth_close;
            for (int c = 0; c < 3; ++c) d[c] += params[mc] * model.expressions[3 * mc + c];
          } else if (j == coupling.mouth_close) {
            for (int c = 0; c < 3; ++c) d[c] *= params[coupling.jaw_open];
          }
          put(slot->weights + j, rotate(d));
        }
      if (slot && p.identity_column >= 0)
        for (int k = 0; k < modes; ++k)
          put(p.identity_column + k, rotate(Vec3{model.identity[3 * k], model.identity[3 * k + 1], model.identity[3 * k + 2]}));
    }
    return count;
  }

  bool host_term_used(const Problem& p, const LossTerm& t) const { return t.name() != "temporal" || p.temporal; }

  // λΣρ(r) of the host terms, and with `lin` their JᵀWJ / JᵀWr (IRLS weights of each term's robust loss).
  // `only`: just that term (the gradient check), else every host term the problem uses.
  double host_cost(const Problem& p, const ActorState& state, Linearization* lin, const LossTerm* only = nullptr) {
    HostView hv;
    build_view(hv, p, state);
    double cost = 0;
    for (const auto& term : host_terms) {
      if (!host_term_used(p, *term) || (only && term.get() != only)) continue;
      const int rows = term->residual_count(hv.view);
      if (rows == 0) continue;
      std::vector<double> r(rows), j(lin ? std::size_t(rows) * p.columns : 0, 0.0);
      term->evaluate(hv.view, r.data(), lin ? j.data() : nullptr);
      const RobustLoss& robust = term->robust();
      for (int i = 0; i < rows; ++i) {
        if (!std::isfinite(r[i])) continue;
        const double a = std::fabs(r[i]), s = robust.scale;
        double rho = 0.5 * r[i] * r[i], w = 1;
        if (robust.kind == RobustLoss::Kind::kHuber && a > s) rho = s * (a - 0.5 * s), w = s / a;
        if (robust.kind == RobustLoss::Kind::kCauchy)
          rho = 0.5 * s * s * std::log1p(r[i] * r[i] / (s * s)), w = 1 / (1 + r[i] * r[i] / (s * s));
        cost += term->weight(p.level) * rho;
        if (!lin) continue;
        const double lw = term->weight(p.level) * w;
        const double* row = j.data() + std::size_t(i) * p.columns;
        for (int a1 = 0; a1 < p.columns; ++a1) {
          if (row[a1] == 0) continue;
          lin->gradient[a1] += lw * row[a1] * r[i];
          for (int b1 = 0; b1 < p.columns; ++b1)
            if (row[b1] != 0) lin->hessian(a1, b1) += lw * row[a1] * row[b1];
        }
      }
    }
    return cost;
  }

  Linearization linearize(Problem& p, const ActorState& state, bool albedo) {
    device.set_specular(static_cast<float>(state.specular));
    Linearization lin;
    lin.hessian = Eigen::MatrixXd::Zero(p.columns, p.columns);
    lin.gradient = Eigen::VectorXd::Zero(p.columns);
    if (albedo) lin.albedo.assign(6 * std::size_t(rig.vertex_count), 0.0f);
    for (FrameSlot& s : p.frames) {
      prepare_frame(p, s, state, true);
      const FrameColumns layout = local_layout(p, s);
      const std::vector<int> map = local_to_global(p, s);
      const ColumnTable table =
          ColumnTable::build(layout, coupling, coupling.parameters(state.frames[s.index].weights));
      const auto derivatives_start = Clock::now();
      DeviceFrameInputs inputs =
          device.linearization_inputs(state.frames[s.index].pose, p.camera, light_of(p, state, s.index), table);
      inputs.key = key_of(p, state, s.index);
      timings.normal_derivatives_ms += ms_since(derivatives_start);
      for (std::size_t t = 0; t < kernels.size(); ++t) {
        DeviceTermKernel& kernel = *kernels[t];
        const auto start = Clock::now();
        load_samples(kernel, s, p.level);
        const NormalEquations eq = kernel.linearize(inputs, table);
        timings.linearize_ms += kernel.last_kernel_ms();
        timings.reduction_ms += ms_since(start) - kernel.last_kernel_ms();
        ++timings.linearizations;
        const auto combine_start = Clock::now();
        if (eq.residuals < 1.5 * s.samples.count() && s.samples.count() > 0)
          log::warning("solve: frame ", state.frames[s.index].frame, ": ", device_terms[t]->name(), " used ",
                       eq.residuals, " of ", 3 * s.samples.count(), " residuals (NaN plate pixels or off-plate samples)");
        lin.cost += eq.cost;
        for (int i = 0; i < eq.columns; ++i) {
          lin.gradient[map[i]] += eq.gradient[i];
          for (int j = 0; j < eq.columns; ++j) lin.hessian(map[i], map[j]) += eq.hessian[std::size_t(i) * eq.columns + j];
        }
        if (albedo) {
          const AlbedoGradient g = kernel.albedo_gradient(rig.vertex_count);
          for (std::size_t k = 0; k < g.size(); ++k) lin.albedo[k] += g[k];
        }
        timings.combine_ms += ms_since(combine_start);
      }
    }
    const auto start = Clock::now();
    lin.cost += host_cost(p, state, &lin);
    timings.combine_ms += ms_since(start);
    return lin;
  }

  // The problem's cost at the frozen samples; `host` false: the image terms' alone.
  double cost(Problem& p, const ActorState& state, bool host = true) {
    device.set_specular(static_cast<float>(state.specular));
    const auto start = Clock::now();
    double total = 0;
    for (FrameSlot& s : p.frames) {
      prepare_frame(p, s, state, false);
      for (auto& kernel : kernels) {
        load_samples(*kernel, s, p.level);
        DeviceFrameInputs inputs = device.inputs(state.frames[s.index].pose, p.camera, light_of(p, state, s.index));
        inputs.key = key_of(p, state, s.index);
        total += kernel->cost(inputs).cost;
      }
    }
    if (host) total += host_cost(p, state, nullptr);
    timings.cost_ms += ms_since(start);
    ++timings.cost_evaluations;
    return total;
  }

  void update_albedo(ActorState& state, const std::vector<float>& g) {
    std::vector<float>& a = state.albedo;
    if (policy.albedo_update == "adam") {
      if (adam_m.size() != a.size()) adam_m.assign(a.size(), 0.0), adam_v.assign(a.size(), 0.0), adam_t = 0;
      ++adam_t;
      const double b1 = 0.9, b2 = 0.999;
      for (int v : face_vertices)
        for (int c = 0; c < 3; ++c) {
          const std::size_t k = 3 * std::size_t(v) + c;
          const double grad = g[6 * std::size_t(v) + c];
          if (g[6 * std::size_t(v) + 3 + c] <= 0) continue;
          adam_m[k] = b1 * adam_m[k] + (1 - b1) * grad;
          adam_v[k] = b2 * adam_v[k] + (1 - b2) * grad * grad;
          const double mh = adam_m[k] / (1 - std::pow(b1, adam_t)), vh = adam_v[k] / (1 - std::pow(b2, adam_t));
          a[k] = static_cast<float>(a[k] - policy.adam_rate * mh / (std::sqrt(vh) + 1e-8));
        }
    } else {
      for (int v : face_vertices)
        for (int c = 0; c < 3; ++c) {
          const double h = g[6 * std::size_t(v) + 3 + c];
          if (h <= 0) continue;
          a[3 * std::size_t(v) + c] = static_cast<float>(a[3 * std::size_t(v) + c] - g[6 * std::size_t(v) + c] / h);
        }
    }
    // Priors: toward the neighbours' mean (smoothness) and the mirror vertex (left/right symmetry).
    const std::vector<float> before = a;
    for (int v : face_vertices)
      for (int c = 0; c < 3; ++c) {
        double mean = 0;
        for (int u : neighbours[v]) mean += before[3 * std::size_t(u) + c];
        double value = before[3 * std::size_t(v) + c];
        if (!neighbours[v].empty()) value += policy.albedo_smoothness * (mean / neighbours[v].size() - value);
        if (mirror[v] >= 0) value += policy.albedo_symmetry * (before[3 * std::size_t(mirror[v]) + c] - value);
        a[3 * std::size_t(v) + c] = static_cast<float>(std::clamp(value, 0.0, 2.0));
      }
    device.set_albedo(a);
  }

  // Levenberg–Marquardt on the problem's columns: columns scaled to unit diagonal, Cholesky in double, the box
  // by a projected active set, steps accepted on the cost at the frozen samples; an albedo update after each
  // accepted step when the stage frees the albedo.
  StageReport levenberg_marquardt(Problem& p, ActorState& state, int iterations, StageReport report) {
    std::vector<double> lo, hi;
    bounds(p, lo, hi);
    // Start nearly undamped (the columns are scaled to a unit diagonal, so μ is relative to each column's own
    // curvature), as Ceres does with its 1e4 trust region: μ = 1 halved every step and left the weakly
    // determined directions (depth, the light's higher bands) where they started after a stage's few iterations.
    double mu = 1e-4;
    for (int it = 0; it < iterations; ++it) {
      Linearization lin = linearize(p, state, p.blocks.albedo);
      if (it == 0) report.levels.push_back({p.level, lin.cost, lin.cost, 0});
      LevelCost& level = report.levels.back();
      level.after = lin.cost;
      if (policy.check_gradients && it == 0) gradient_checks(p, state, report);
      const std::vector<double> x = gather(p, state);
      auto start = Clock::now();
      const std::vector<double> gradient(lin.gradient.data(), lin.gradient.data() + lin.gradient.size());
      const ScaledNormalEquations scaled =
          ScaledNormalEquations::of(lin.hessian.data(), p.columns, gradient.data(), free_columns(x, lo, hi, gradient));
      const int n = static_cast<int>(scaled.columns.size());
      bool accepted = false;
      double trial_cost = lin.cost, model_decrease = 0;
      ActorState trial = state;
      for (int attempt = 0; attempt < 8 && n > 0; ++attempt) {
        if (attempt > 0) start = Clock::now();  // the previous attempt's cost evaluation is in cost_ms
        const std::vector<double> xn = scaled.step(x, mu, lo, hi);
        if (log::level() <= log::Level::kDebug) model_decrease = scaled.model_decrease(x, xn);  // for the line below
        trial = state;
        scatter(p, xn, trial);
        timings.step_ms += ms_since(start);
        trial_cost = cost(p, trial);
        if (std::isfinite(trial_cost) && trial_cost < lin.cost) {
          accepted = true;
          mu = std::max(mu / 3, 1e-7);
          break;
        }
        mu *= 6;
      }
      report.iterations++;
      level.iterations++;
      log::debug("solve: LM level ", p.level, " iteration ", it, ": cost ", lin.cost, accepted ? " -> " : " (rejected) ",
                 trial_cost, " (the model predicted ", lin.cost - model_decrease, "), mu ", mu, ", ", n, " free of ",
                 p.columns, " columns, ", p.frames.front().samples.count(), " samples on the first frame");
      if (!accepted) break;
      const bool small = lin.cost - trial_cost < 1e-5 * lin.cost;
      state.frames.swap(trial.frames);
      state.light = trial.light;
      state.key = trial.key;
      state.identity = trial.identity;
      state.specular = trial.specular;
      level.after = trial_cost;
      if (p.blocks.albedo && in.solve_albedo) update_albedo(state, lin.albedo);
      if (small && !p.blocks.albedo) break;
    }
    return report;
  }

  // A key light's direction is not found by descent from an arbitrary start: its shadows pull only where they fall,
  // and the unshadowed key is the SH light's band 1 again. So before the first stage that frees it, each of
  // key_candidates() is tried with its own shadows from radiance 0 in one Gauss-Newton step of the light block on
  // the keyframes at `level` (the light is linear in the SH and the radiance, so one step is their least-squares
  // fit), and the candidate whose step ends at the lowest cost is kept with its light.
  void choose_key(ActorState& state, int level) {
    const auto start = Clock::now();
    StageBlocks light;
    light.light = true;
    double best = kInf;
    ActorState chosen = state;
    for (const auto& direction : key_candidates()) {
      ActorState trial = state;
      trial.key.direction = direction;
      trial.key.radiance = {0, 0, 0};
      Problem p = make_problem(trial.keyframes, light, true, level, false);
      const StageReport r = levenberg_marquardt(p, trial, 1, StageReport{});
      if (r.levels.empty()) continue;
      log::debug("solve: key light toward (", direction[0], ", ", direction[1], ", ", direction[2], "): cost ",
                 r.levels.back().before, " -> ", r.levels.back().after, ", radiance (", trial.key.radiance[0], ", ",
                 trial.key.radiance[1], ", ", trial.key.radiance[2], ")");
      if (!trial.key.on()) continue;
      if (r.levels.back().after < best) best = r.levels.back().after, chosen = trial;
    }
    if (!chosen.key.on()) {
      log::info("solve: no key light direction lowers the cost; the key stays off (radiance 0)");
      return;
    }
    state.light = chosen.light;
    state.key = chosen.key;
    log::info("solve: key light chosen among ", key_candidates().size(), " directions at level ", level, " in ",
              ms_since(start) / 1000, " s: toward (", state.key.direction[0], ", ", state.key.direction[1], ", ",
              state.key.direction[2], "), radiance (", state.key.radiance[0], ", ", state.key.radiance[1], ", ",
              state.key.radiance[2], ")");
  }

  // Sets frame `index`'s weights to `neighbour` unless its own weights cost less, each at the tracking's finest
  // pyramid level with its own samples (per 1000 residuals, so the two are comparable). Only the image terms
  // judge: the sparsity prior and the detector's bias would otherwise prefer whichever start has the smaller
  // weights or sits nearer the landmarks, not the one nearer the plate. The finest level, because a coarser
  // one compares the model's point samples with a box-filtered plate: on the synthetic shot that mismatch is
  // larger than the noise and picked a neighbour's pursed lips over the frame's own, true ones.
  void choose_start(ActorState& state, int index, const std::vector<double>& neighbour) {
    const int level = policy.tracking.levels.empty() ? 0 : policy.tracking.levels.back();
    ActorFrame& f = state.frames[index];
    auto cost_with = [&](const std::vector<double>& weights) {
      f.weights = weights;
      Problem p = make_problem({index}, policy.tracking.blocks, !policy.per_frame_light, level, false);
      prepare_frame(p, p.frames.front(), state, true);
      return cost(p, state, false);
    };
    const std::vector<double> own = f.weights;
    const double own_cost = own.size() == neighbour.size() ? cost_with(own) : kInf;
    if (cost_with(neighbour) <= own_cost) return;
    f.weights = own;
    log::debug("solve: frame ", f.frame, " starts from its own init's weights");
  }

  void gradient_checks(Problem& p, const ActorState& state, StageReport& report) {
    const FrameSlot& s = p.frames.front();
    const ActorFrame& f = state.frames[s.index];
    FrameParameters at{f.pose, coupling.parameters(f.weights), state.identity, light_of(p, state, s.index),
                       key_of(p, state, s.index), static_cast<float>(state.specular)};
    for (const auto& term : device_terms) {
      for (const BlockGradientCheck& c :
           check_device_term_gradient(*term, rig, modes, s.samples, s.window, state.albedo, at, local_layout(p, s), p.camera)) {
        char line[160];
        std::snprintf(line, sizeof line, "%s %s %.2e", c.term.c_str(), c.block.c_str(), c.relative_error);
        report.gradient_checks.push_back(line);
        if (c.relative_error > 1e-2)
          log::warning("gradient check: term '", c.term, "' block '", c.block, "' disagrees with finite differences (",
                       c.analytic, " vs ", c.numeric, ", relative ", c.relative_error, ")");
      }
    }
    // Host terms: their JᵀWr per block of the first frame (and the actor's blocks) against central differences of
    // their cost, with the landmark placements frozen as in the linearisation.
    const std::vector<double> x = gather(p, state);
    struct Block {
      const char* name;
      int first, size;
      double step;
    };
    std::vector<Block> blocks;
    if (s.pose >= 0) blocks.push_back({"pose rotation", s.pose, 3, 1e-5}), blocks.push_back({"pose translation", s.pose + 3, 3, 1e-4});
    if (s.weights >= 0) blocks.push_back({"weights", s.weights, rig.expression_count(), 1e-5});
    const int light = s.light >= 0 ? s.light : p.shared_light_column;
    if (light >= 0) blocks.push_back({"light", light, light_columns(), 1e-5});
    if (p.identity_column >= 0) blocks.push_back({"identity", p.identity_column, modes, 1e-5});
    for (const auto& term : host_terms) {
      if (!host_term_used(p, *term)) continue;
      Linearization lin;
      lin.hessian = Eigen::MatrixXd::Zero(p.columns, p.columns);
      lin.gradient = Eigen::VectorXd::Zero(p.columns);
      host_cost(p, state, &lin, term.get());
      for (const Block& b : blocks) {
        double norm = 0, analytic = 0;
        std::vector<double> d(b.size);
        for (int i = 0; i < b.size; ++i) {
          d[i] = std::sin(12.9898 * (i + 1) + 78.233 * b.first);
          norm += d[i] * d[i];
        }
        double gradient_norm = 0;
        for (int i = 0; i < b.size; ++i) {
          d[i] /= std::sqrt(norm);
          analytic += lin.gradient[b.first + i] * d[i];
          gradient_norm += lin.gradient[b.first + i] * lin.gradient[b.first + i];
        }
        auto moved = [&](double h) {
          std::vector<double> xm = x;
          for (int i = 0; i < b.size; ++i) xm[b.first + i] += h * d[i];
          ActorState m = state;
          scatter(p, xm, m);
          return host_cost(p, m, nullptr, term.get());
        };
        const double numeric = (moved(b.step) - moved(-b.step)) / (2 * b.step);
        const double scale = std::max(std::sqrt(gradient_norm), std::fabs(numeric));
        if (scale == 0) continue;
        const double error = std::fabs(analytic - numeric) / scale;
        char line[160];
        std::snprintf(line, sizeof line, "%s %s %.2e", term->name().c_str(), b.name, error);
        report.gradient_checks.push_back(line);
        if (error > 1e-2)
          log::warning("gradient check: term '", term->name(), "' block '", b.name, "' disagrees with finite differences (",
                       analytic, " vs ", numeric, ", relative ", error, ")");
      }
    }
  }

  compute::Context& context;
  SolvePolicy policy;
  ActorInputs in;
  const Rig& rig;
  int modes;
  WeightCoupling coupling;
  DeviceRig device;
  std::vector<std::unique_ptr<LossTerm>> device_terms, host_terms;
  std::vector<std::unique_ptr<DeviceTermKernel>> kernels;
  long draws = 0;                                          // sample draws so far (FrameSlot::generation)
  std::map<const DeviceTermKernel*, long> loaded_generation;  // the draw each kernel holds
  std::unique_ptr<LossTerm> rms_term;
  std::unique_ptr<DeviceTermKernel> rms_kernel;
  std::map<std::pair<int, int>, Image> plates;
  std::vector<std::vector<int>> neighbours;
  std::vector<int> mirror, face_vertices;
  std::vector<double> adam_m, adam_v;
  int adam_t = 0;
  Timings timings;
};

ActorSolver::ActorSolver(compute::Context& context, const PluginHost& plugins, const SolvePolicy& policy,
                         ActorInputs inputs)
    : impl_(std::make_unique<Impl>(context, plugins, policy, std::move(inputs))) {}

ActorSolver::~ActorSolver() = default;

const ActorSolver::Timings& ActorSolver::timings() const { return impl_->timings; }

void ActorSolver::choose_keyframes(ActorState& state) const {
  if (!state.keyframes.empty()) return;
  std::vector<int> ok;
  for (int i = 0; i < static_cast<int>(state.frames.size()); ++i)
    if (state.frames[i].status == FrameStatus::kOk) ok.push_back(i);
  if (ok.empty()) return;
  auto distance = [&](int a, int b) {
    const ActorFrame &fa = state.frames[a], &fb = state.frames[b];
    double d = 0;
    for (int k = 0; k < 3; ++k) d += 100 * std::pow(fa.pose.rotation[k] - fb.pose.rotation[k], 2);
    for (std::size_t j = 0; j < fa.weights.size(); ++j) d += std::pow(fa.weights[j] - fb.weights[j], 2);
    return d;
  };
  // The most frontal first, then each time the frame farthest from those chosen.
  int first = ok.front();
  for (int i : ok)
    if (std::hypot(state.frames[i].pose.rotation[0], state.frames[i].pose.rotation[1]) <
        std::hypot(state.frames[first].pose.rotation[0], state.frames[first].pose.rotation[1]))
      first = i;
  state.keyframes = {first};
  while (static_cast<int>(state.keyframes.size()) < std::min<int>(impl_->policy.keyframes, ok.size())) {
    int best = -1;
    double best_d = -1;
    for (int i : ok) {
      double d = kInf;
      for (int k : state.keyframes) d = std::min(d, distance(i, k));
      if (d > best_d) best_d = d, best = i;
    }
    state.keyframes.push_back(best);
  }
  std::sort(state.keyframes.begin(), state.keyframes.end());
}

void StageReport::add(const StageReport& other) {
  iterations += other.iterations;
  for (const LevelCost& o : other.levels) {
    auto same = std::find_if(levels.begin(), levels.end(), [&](const LevelCost& l) { return l.level == o.level; });
    if (same == levels.end()) {
      levels.push_back(o);
      continue;
    }
    same->before += o.before;
    same->after += o.after;
    same->iterations += o.iterations;
  }
}

std::string StageReport::level_costs() const {
  std::ostringstream text;
  text << std::setprecision(5);
  for (std::size_t k = 0; k < levels.size(); ++k)
    text << (k ? ", " : "") << "level " << levels[k].level << ": " << levels[k].before << " -> " << levels[k].after;
  if (levels.empty()) text << "-";
  return text.str();
}

StageReport ActorSolver::solve_keyframes(ActorState& state, const SolveStage& stage) {
  Impl& m = *impl_;
  StageReport report;
  report.name = "keyframes:" + stage.name;
  // A stage whose blocks are all given for this actor (a known actor's identity and albedo) has nothing to
  // solve. One policy serves the known and the unknown actors of a shot, so it is skipped, not refused.
  const StageBlocks& b = stage.blocks;
  if (!b.pose && !b.weights && !b.light && !b.specular && !(b.identity && m.in.solve_identity)) {
    log::warning("solve: ", report.name, " (", stage.blocks.text(),
                 ") frees no block of this actor that is solved (its identity and albedo are given); skipped");
    return report;
  }
  const auto start = Clock::now();
  m.device.set_albedo(state.albedo);
  if (m.policy.key_light && b.light && !state.key.on() && !stage.levels.empty()) m.choose_key(state, stage.levels.front());
  for (int level : stage.levels) {
    Problem p = m.make_problem(state.keyframes, stage.blocks, true, level, false);
    report = m.levenberg_marquardt(p, state, stage.iterations, report);
  }
  report.seconds = ms_since(start) / 1000;
  log::info("solve: ", report.name, " (", stage.blocks.text(), ", ", state.keyframes.size(), " keyframes): cost at ",
            report.level_costs(), " in ", report.iterations, " iterations, ", report.seconds, " s");
  if (m.policy.key_light && b.light) {
    const KeyLight& k = state.key;
    log::info("solve: ", report.name, ": key light toward (", k.direction[0], ", ", k.direction[1], ", ",
              k.direction[2], "), radiance (", k.radiance[0], ", ", k.radiance[1], ", ", k.radiance[2], ")");
  }
  return report;
}

StageReport ActorSolver::track(ActorState& state, int index) {
  Impl& m = *impl_;
  StageReport report;
  report.name = "tracking";
  const auto start = Clock::now();
  m.device.set_albedo(state.albedo);
  for (int level : m.policy.tracking.levels) {
    Problem p = m.make_problem({index}, m.policy.tracking.blocks, !m.policy.per_frame_light, level, false);
    report = m.levenberg_marquardt(p, state, m.policy.tracking.iterations, report);
  }
  report.seconds = ms_since(start) / 1000;
  return report;
}

StageReport ActorSolver::refine_window(ActorState& state, int first, int count) {
  Impl& m = *impl_;
  StageReport report;
  report.name = "window";
  const auto start = Clock::now();
  m.device.set_albedo(state.albedo);
  std::vector<int> frames, context;
  for (int i = first; i < first + count && i < static_cast<int>(state.frames.size()); ++i)
    if (state.frames[i].status == FrameStatus::kOk) frames.push_back(i);
  for (int i : {first - 2, first - 1, first + count, first + count + 1})
    if (i >= 0 && i < static_cast<int>(state.frames.size()) && state.frames[i].status == FrameStatus::kOk)
      context.push_back(i);
  if (frames.size() < 2) return report;
  StageBlocks blocks;
  blocks.pose = blocks.weights = true;
  Problem p = m.make_problem(frames, blocks, !m.policy.per_frame_light, 0, true, context);
  report = m.levenberg_marquardt(p, state, m.policy.window_iterations, report);
  report.seconds = ms_since(start) / 1000;
  return report;
}

double ActorSolver::photometric_rms(const ActorState& state, int index, int level) {
  Impl& m = *impl_;
  if (!m.rms_kernel) return 0;
  m.device.set_albedo(state.albedo);
  m.device.set_specular(static_cast<float>(state.specular));
  Problem p = m.make_problem({index}, StageBlocks{}, !m.policy.per_frame_light, level, false);
  FrameSlot& s = p.frames.front();
  m.prepare_frame(p, s, state, true);
  m.rms_kernel->set_samples(s.samples, m.rig.triangles, m.rig.vertex_count);
  m.rms_kernel->set_plate(s.window);
  DeviceFrameInputs inputs = m.device.inputs(state.frames[index].pose, p.camera, m.light_of(p, state, index));
  inputs.key = m.key_of(p, state, index);
  const NormalEquations e = m.rms_kernel->cost(inputs);
  return e.residuals > 0 ? std::sqrt(2 * e.cost / e.residuals) : 0.0;
}

std::vector<StageReport> ActorSolver::run(ActorState& state, const std::function<void(int, int)>& progress,
                                          const std::function<void(const ActorState&)>& checkpoint) {
  Impl& m = *impl_;
  std::vector<StageReport> reports;
  choose_keyframes(state);
  if (state.keyframes.empty()) {
    log::warning("solve: no frame with an init to start from; nothing solved");
    return reports;
  }
  if (!m.policy.per_frame_light)
    for (ActorFrame& f : state.frames) f.light = state.light, f.key = state.key;
  // Resume: the stages a checkpoint's state has completed are not run again (DESIGN.md §9).
  std::size_t first_stage = 0;
  const bool past_keyframes = state.stage == "tracking" || state.stage == "windows";
  for (std::size_t k = 0; k < m.policy.stages.size(); ++k)
    if (past_keyframes || state.stage == "keyframes:" + m.policy.stages[k].name) first_stage = k + 1;
  for (std::size_t k = first_stage; k < m.policy.stages.size(); ++k) {
    reports.push_back(solve_keyframes(state, m.policy.stages[k]));
    state.stage = "keyframes:" + m.policy.stages[k].name;
    if (checkpoint) checkpoint(state);
  }
  if (!past_keyframes)
    for (int k : state.keyframes)
      state.frames[k].light = state.light, state.frames[k].key = state.key, state.frames[k].tracked = true;
  m.device.set_albedo(state.albedo);
  const auto start = Clock::now();
  StageReport tracking;
  tracking.name = "tracking";
  int done = 0, total = 0;
  for (const ActorFrame& f : state.frames) total += f.status == FrameStatus::kOk && !f.tracked;
  int previous = -1;
  for (int i = 0; i < static_cast<int>(state.frames.size()); ++i) {
    ActorFrame& f = state.frames[i];
    if (f.status != FrameStatus::kOk) continue;
    if (f.tracked) {
      previous = i;
      continue;
    }
    // From its neighbour's light and this frame's own landmark pose; the weights from the neighbour or from this
    // frame's own init, whichever costs less: a blink or a jaw that moves faster than the frame rate leaves the
    // neighbour's weights in a basin (a closed lid over an open eye) that the photometric term does not leave.
    const int from = previous >= 0 ? previous : state.keyframes.front();
    f.light = state.frames[from].light;
    f.key = state.frames[from].key;
    try {
      m.choose_start(state, i, state.frames[from].weights);
      tracking.add(track(state, i));
    } catch (const Error& e) {
      state.frames[i].status = FrameStatus::kFailed;
      state.frames[i].reason = e.what();
      log::warning("solve: frame ", state.frames[i].frame, " failed: ", e.what());
    }
    // Not through `f`: an accepted LM step swaps in the trial's frames, so `f` no longer refers to this frame.
    state.frames[i].tracked = true;
    previous = i;
    ++done;
    if (progress) progress(done, total);
    if (checkpoint && m.policy.checkpoint_every > 0 && done % m.policy.checkpoint_every == 0) checkpoint(state);
  }
  tracking.seconds = ms_since(start) / 1000;
  if (!past_keyframes || done > 0) {
    state.stage = "tracking";
    reports.push_back(tracking);
    log::info("solve: tracking ", done, " frames: cost at ", tracking.level_costs(), " in ", tracking.iterations,
              " iterations, ", tracking.seconds, " s");
    if (checkpoint) checkpoint(state);
  }
  if (m.policy.window >= 2 && state.stage != "windows") {
    const auto wstart = Clock::now();
    StageReport windows;
    windows.name = "windows";
    const int step = std::max(1, m.policy.window / 2);
    for (int first = 0; first < static_cast<int>(state.frames.size()); first += step) {
      try {
        windows.add(refine_window(state, first, m.policy.window));
      } catch (const Error& e) {
        log::warning("solve: window at frame ", state.frames[first].frame, " left as tracked: ", e.what());
      }
      if (first + m.policy.window >= static_cast<int>(state.frames.size())) break;
    }
    windows.seconds = ms_since(wstart) / 1000;
    state.stage = "windows";
    reports.push_back(windows);
    log::info("solve: windows of ", m.policy.window, ": cost at ", windows.level_costs(), " in ", windows.iterations,
              " iterations, ", windows.seconds, " s");
    if (checkpoint) checkpoint(state);
  }
  for (int i = 0; i < static_cast<int>(state.frames.size()); ++i)
    if (state.frames[i].status == FrameStatus::kOk) state.frames[i].photometric_rms = photometric_rms(state, i);
  return reports;
}

}  // namespace facelab
