#include "facelab/linearize.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "facelab/error.h"
#include "facelab/plugin/loss.h"
#include "shared/linearize.h"

namespace facelab {
namespace {

constexpr const char* kProgram = "linearize.cl";
constexpr int kChunk = 16;
constexpr const char* kMarker = "/* FACELAB_LOSS_FUNCTION */";

int upper_entries(int columns) { return columns * (columns + 1) / 2; }

// Row-major upper triangle, (i, j) per entry: (0,0), (0,1), ..., (0,P−1), (1,1), ...
std::vector<std::int32_t> entry_table(int columns) {
  std::vector<std::int32_t> table;
  table.reserve(2 * upper_entries(columns));
  for (int i = 0; i < columns; ++i)
    for (int j = i; j < columns; ++j) {
      table.push_back(i);
      table.push_back(j);
    }
  return table;
}

// The tiles (i0, j0) of [J | r]ᵀ[J | r] that hold an entry of JᵀWJ's upper triangle or of JᵀWr (column P), in
// row-major order: i0 in steps of the tile's rows, j0 in steps of its width, aligned, from the tile that reaches
// the diagonal to the one that holds column P.
std::vector<std::int32_t> tile_table(int columns, ReductionTile tile) {
  std::vector<std::int32_t> table;
  for (int i0 = 0; i0 < columns; i0 += tile.rows)
    for (int j0 = i0 / tile.width * tile.width; j0 <= columns; j0 += tile.width) {
      table.push_back(i0);
      table.push_back(j0);
    }
  return table;
}

int round_up(int n, int step) { return (n + step - 1) / step * step; }

std::string with_loss_function(const std::string& kernel, const std::string& loss) {
  const auto at = kernel.find(kMarker);
  if (at == std::string::npos)
    throw Error(ErrorKind::kInternal, "linearize.cl has no loss-function marker").kernel(kProgram);
  return kernel.substr(0, at) + loss + kernel.substr(at + std::string(kMarker).size());
}

// In place along `count` values `stride` apart: the cubic B-spline prefilter (one pole z = √3 − 2, gain 6,
// mirror-symmetric boundaries; Unser 1999).
void prefilter_line(float* v, int count, int stride) {
  if (count < 2) return;
  const double z = std::sqrt(3.0) - 2.0;
  std::vector<double> c(count);
  for (int k = 0; k < count; ++k) c[k] = 6.0 * v[std::size_t(k) * stride];
  // Causal initial value: Σ z^k c[k] over the horizon where z^k is negligible.
  const int horizon = std::min(count, 24);
  double sum = 0, zk = 1;
  for (int k = 0; k < horizon; ++k, zk *= z) sum += zk * c[k];
  c[0] = sum;
  for (int k = 1; k < count; ++k) c[k] += z * c[k - 1];
  c[count - 1] = (z / (z * z - 1.0)) * (c[count - 1] + z * c[count - 2]);
  for (int k = count - 2; k >= 0; --k) c[k] = z * (c[k + 1] - c[k]);
  for (int k = 0; k < count; ++k) v[std::size_t(k) * stride] = static_cast<float>(c[k]);
}

}  // namespace

int column_lanes(const compute::DeviceInfo& device) { return device.is_gpu ? 1 : 8; }

PlateWindow make_plate_window(const Image& plate, const PixelRegion& region) {
  PlateWindow w;
  const int x0 = std::clamp(region.x0, 0, plate.width), x1 = std::clamp(region.x1, 0, plate.width);
  const int y0 = std::clamp(region.y0, 0, plate.height), y1 = std::clamp(region.y1, 0, plate.height);
  w.x0 = x0;
  w.y0 = y0;
  w.pixels.width = std::max(1, x1 - x0);
  w.pixels.height = std::max(1, y1 - y0);
  w.pixels.rgb.assign(std::size_t(w.pixels.width) * w.pixels.height * 3, 0.0f);
  std::vector<std::uint8_t> missing(std::size_t(w.pixels.width) * w.pixels.height, 0);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const std::size_t i = std::size_t(y - y0) * w.pixels.width + (x - x0);
      const float* p = plate.pixel(x, y);
      for (int c = 0; c < 3; ++c) {
        if (std::isfinite(p[c])) w.pixels.rgb[3 * i + c] = p[c];
        else missing[i] = 1;
      }
    }
  // NaN would spread along every row and column it is filtered with: filter with 0 there, then mark it again.
  const int width = w.pixels.width, height = w.pixels.height;
  for (int y = 0; y < height; ++y)
    for (int c = 0; c < 3; ++c) prefilter_line(w.pixels.rgb.data() + 3 * std::size_t(y) * width + c, width, 3);
  for (int x = 0; x < width; ++x)
    for (int c = 0; c < 3; ++c) prefilter_line(w.pixels.rgb.data() + 3 * std::size_t(x) + c, height, 3 * width);
  for (std::size_t i = 0; i < missing.size(); ++i)
    if (missing[i])
      for (int c = 0; c < 3; ++c) w.pixels.rgb[3 * i + c] = std::numeric_limits<float>::quiet_NaN();
  return w;
}

Image face_level_window(const Image& coarse, const Image& plate, int level, const PixelRegion& region,
                        const std::vector<std::uint8_t>& covered, const PixelRegion& covered_region) {
  if (level < 1) throw Error(ErrorKind::kUsage, "face_level_window is for pyramid levels >= 1, not " + std::to_string(level));
  if (covered.size() != std::size_t(std::max(0L, covered_region.pixel_count())))
    throw Error(ErrorKind::kUsage, "the coverage has " + std::to_string(covered.size()) + " flags for a region of " +
                                       std::to_string(covered_region.pixel_count()) + " pixels");
  const int x0 = std::clamp(region.x0, 0, coarse.width), x1 = std::clamp(region.x1, 0, coarse.width);
  const int y0 = std::clamp(region.y0, 0, coarse.height), y1 = std::clamp(region.y1, 0, coarse.height);
  const int step = 1 << level;
  Image out;
  out.width = std::max(1, x1 - x0);
  out.height = std::max(1, y1 - y0);
  out.rgb.assign(std::size_t(out.width) * out.height * 3, 0.0f);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      float* o = out.pixel(x - x0, y - y0);
      const float* box = coarse.pixel(x, y);
      float sum[3] = {0, 0, 0};
      int marked = 0, inside = 0;
      for (int fy = y * step; fy < (y + 1) * step; ++fy)
        for (int fx = x * step; fx < (x + 1) * step; ++fx) {
          if (fx < covered_region.x0 || fx >= covered_region.x1 || fy < covered_region.y0 ||
              fy >= covered_region.y1 || fx >= plate.width || fy >= plate.height)
            continue;
          ++inside;
          if (!covered[std::size_t(fy - covered_region.y0) * covered_region.width() + (fx - covered_region.x0)])
            continue;
          const float* p = plate.pixel(fx, fy);
          for (int c = 0; c < 3; ++c) sum[c] += p[c];
          ++marked;
        }
      for (int c = 0; c < 3; ++c) o[c] = marked > 0 && marked < inside ? sum[c] / marked : box[c];
    }
  return out;
}

std::vector<int> SurfaceSamples::vertices(const std::vector<std::int32_t>& rig_triangles, int vertex_count) const {
  std::vector<std::uint8_t> read(vertex_count, 0);
  for (std::int32_t t : triangles)
    for (int k = 0; k < 3; ++k) read[rig_triangles[3 * t + k]] = 1;
  std::vector<int> out;
  for (int v = 0; v < vertex_count; ++v)
    if (read[v]) out.push_back(v);
  return out;
}

static_assert(kKeyColumns == FL_KEY_COLUMNS, "facelab/linearize.h and kernels/shared/linearize.h disagree");

int FrameColumns::count() const {
  return (pose ? 6 : 0) + (weights ? expression_count : 0) + (light ? 27 : 0) + (key ? kKeyColumns : 0) +
         (identity ? identity_modes : 0) + (specular ? 1 : 0);
}
int FrameColumns::weights_offset() const { return weights ? (pose ? 6 : 0) : -1; }
int FrameColumns::light_offset() const {
  return light ? (pose ? 6 : 0) + (weights ? expression_count : 0) : -1;
}
int FrameColumns::key_offset() const {
  return key ? (pose ? 6 : 0) + (weights ? expression_count : 0) + (light ? 27 : 0) : -1;
}
int FrameColumns::identity_offset() const {
  return identity ? (pose ? 6 : 0) + (weights ? expression_count : 0) + (light ? 27 : 0) + (key ? kKeyColumns : 0)
                  : -1;
}
int FrameColumns::specular_offset() const {
  return specular ? count() - 1 : -1;
}

WeightCoupling WeightCoupling::of(const std::vector<std::string>& expressions) {
  WeightCoupling c;
  for (int j = 0; j < static_cast<int>(expressions.size()); ++j) {
    if (expressions[j] == "mouthClose") c.mouth_close = j;
    if (expressions[j] == "jawOpen") c.jaw_open = j;
  }
  if (c.mouth_close < 0 || c.jaw_open < 0) c.mouth_close = c.jaw_open = -1;
  return c;
}

std::vector<double> WeightCoupling::weights(const std::vector<double>& parameters) const {
  std::vector<double> w = parameters;
  if (mouth_close >= 0) w[mouth_close] = parameters[mouth_close] * parameters[jaw_open];
  return w;
}

std::vector<double> WeightCoupling::parameters(const std::vector<double>& weights) const {
  std::vector<double> p = weights;
  if (mouth_close >= 0) {
    const double jaw = weights[jaw_open];
    p[mouth_close] = jaw > 1e-6 ? std::clamp(weights[mouth_close] / jaw, 0.0, 1.0) : 0.0;
  }
  return p;
}

std::vector<std::int32_t> ColumnTable::geometric_blocks() const {
  std::vector<std::int32_t> blocks(std::max(1, fl_column_stride(count()) / FL_COLUMN_BLOCK), 0);
  for (int c = 0; c < count(); ++c)
    if (columns[4 * c] == FL_COLUMN_GEOMETRIC) blocks[c / FL_COLUMN_BLOCK] = 1;
  return blocks;
}

ColumnTable ColumnTable::build(const FrameColumns& layout, const WeightCoupling& coupling,
                               const std::vector<double>& weight_parameters) {
  ColumnTable t;
  auto add = [&t](int kind, int index, int a, float ca, int b, float cb) {
    t.columns.insert(t.columns.end(), {kind, index, a, b});
    t.coefficients.insert(t.coefficients.end(), {ca, cb});
  };
  if (layout.pose) {
    for (int k = 0; k < 3; ++k) add(FL_COLUMN_ROTATION, k, -1, 0, -1, 0);
    for (int k = 0; k < 3; ++k) add(FL_COLUMN_TRANSLATION, k, -1, 0, -1, 0);
  }
  if (layout.weights) {
    if (static_cast<int>(weight_parameters.size()) != layout.expression_count)
      throw Error(ErrorKind::kInternal, "weights block of " + std::to_string(weight_parameters.size()) +
                                            " parameters for " + std::to_string(layout.expression_count) +
                                            " expressions");
    const int first = layout.identity_modes;  // expressions follow the identity modes on the device
    for (int j = 0; j < layout.expression_count; ++j) {
      if (j == coupling.jaw_open)
        add(FL_COLUMN_GEOMETRIC, j, first + j, 1.0f, first + coupling.mouth_close,
            static_cast<float>(weight_parameters[coupling.mouth_close]));
      else if (j == coupling.mouth_close)
        add(FL_COLUMN_GEOMETRIC, j, first + j, static_cast<float>(weight_parameters[coupling.jaw_open]), -1, 0);
      else
        add(FL_COLUMN_GEOMETRIC, j, first + j, 1.0f, -1, 0);
    }
  }
  if (layout.light)
    for (int k = 0; k < 27; ++k) add(FL_COLUMN_LIGHT, k, -1, 0, -1, 0);
  if (layout.key)
    for (int k = 0; k < kKeyColumns; ++k) add(FL_COLUMN_KEY, k, -1, 0, -1, 0);
  if (layout.identity)
    for (int k = 0; k < layout.identity_modes; ++k) add(FL_COLUMN_GEOMETRIC, k, k, 1.0f, -1, 0);
  if (layout.specular) add(FL_COLUMN_SPECULAR, 0, -1, 0, -1, 0);
  return t;
}

NormalEquations::NormalEquations(int column_count)
    : columns(column_count),
      hessian(static_cast<std::size_t>(column_count) * column_count, 0.0),
      gradient(column_count, 0.0) {}

void NormalEquations::add(const NormalEquations& other) {
  if (other.columns != columns) throw Error(ErrorKind::kInternal, "adding normal equations of other columns");
  for (std::size_t i = 0; i < hessian.size(); ++i) hessian[i] += other.hessian[i];
  for (std::size_t i = 0; i < gradient.size(); ++i) gradient[i] += other.gradient[i];
  cost += other.cost;
  residuals += other.residuals;
}

static_assert(kFrameConstants == FL_FRAME_FLOATS, "facelab/linearize.h and kernels/shared/linearize.h disagree");

std::array<float, kFrameConstants> frame_constants(const Pose& pose, const Intrinsics& camera, float specular,
                                                   const KeyLight& key) {
  std::array<float, kFrameConstants> f{};
  const Mat3 r = pose.matrix();
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) f[FL_FRAME_POSE + 4 * row + col] = static_cast<float>(r[row][col]);
    f[FL_FRAME_POSE + 4 * row + 3] = static_cast<float>(pose.translation[row]);
  }
  const Mat3 jl = left_jacobian_so3(pose.rotation);
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) f[FL_FRAME_JL + 3 * row + col] = static_cast<float>(jl[row][col]);
  const Distortion d = camera.distortion.value_or(Distortion{});
  const double k[6] = {camera.fx, camera.fy, camera.cx, camera.cy, d.k1, d.k2};
  for (int i = 0; i < 6; ++i) f[FL_FRAME_CAMERA + i] = static_cast<float>(k[i]);
  f[FL_FRAME_SPECULAR] = specular;
  const std::array<float, 6> packed = key.packed();
  for (int i = 0; i < FL_KEY_FLOATS; ++i) f[FL_FRAME_KEY + i] = packed[i];
  const auto tangents = key_tangents(key.direction);
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < 3; ++c) f[FL_FRAME_KEY_TANGENTS + 3 * k + c] = tangents[k][c];
  return f;
}

DeviceTermKernel::DeviceTermKernel(compute::Context& context, const LossTerm& term, ReductionTile tile,
                                   KernelParts parts)
    : context_(context), term_(term), source_(term.device_source()), params_(term.parameters()), parts_(parts) {
  if (!term.device())
    throw Error(ErrorKind::kUsage, "loss term '" + term.name() + "' is a host term, not a device term");
  const bool gpu = context_.device().is_gpu;
  group_size_ = gpu ? 256 : 64;
  samples_per_group_ = gpu ? 512 : 256;
  tile_.rows = tile.rows > 0 ? tile.rows : 8;
  tile_.width = tile.width > 0 ? tile.width : column_lanes(context_.device());
  if ((tile_.width != 1 && tile_.width != 4 && tile_.width != 8) || tile_.rows > 16)
    throw Error(ErrorKind::kUsage, "a reduction tile is 1 to 16 rows by 1, 4 or 8 columns, not " +
                                       std::to_string(tile_.rows) + "x" + std::to_string(tile_.width))
        .kernel("linearize");
  cl_int status = CL_SUCCESS;
  params_buffer_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, FACELAB_SAMPLE_MAX_PARAMS * sizeof(float),
                              nullptr, &status);
  compute::check(status, "allocating the loss parameters", kProgram);
  compute::check(context_.queue().enqueueWriteBuffer(params_buffer_, CL_TRUE, 0,
                                                     FACELAB_SAMPLE_MAX_PARAMS * sizeof(float), params_.data()),
                 "writing the loss parameters", kProgram);
  frame_buffer_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, FL_FRAME_FLOATS * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the frame constants", kProgram);
  light_buffer_ = cl::Buffer(context_.context(), CL_MEM_READ_ONLY, 27 * sizeof(float), nullptr, &status);
  compute::check(status, "allocating the light", kProgram);
  // The cost kernel does not depend on the column count; build it (and so the term's source) now, so that a
  // term whose source does not compile is refused before the solve starts.
  const cl::Program program = linearize_kernel(6).getInfo<CL_KERNEL_PROGRAM>();
  cost_kernel_ = cl::Kernel(program, "evaluate_cost", &status);
  compute::check(status, "creating kernel evaluate_cost", "evaluate_cost");
  gather_kernel_ = cl::Kernel(program, "albedo_gather", &status);
  compute::check(status, "creating kernel albedo_gather", "albedo_gather");
}

int DeviceTermKernel::samples_per_chunk() const { return kChunk; }

cl::Kernel& DeviceTermKernel::linearize_kernel(int columns) {
  if (auto it = linearize_kernels_.find(columns); it != linearize_kernels_.end()) return it->second;
  std::vector<std::int32_t> tiles = tile_table(columns, tile_);
  const int tile_count = static_cast<int>(tiles.size() / 2);
  // The row holds the columns and the residual, and reaches as far as the last tile's rows and width and the
  // fill's column blocks do.
  const int row_stride =
      std::max({round_up(columns + 1, tile_.width), round_up(columns, tile_.rows), fl_column_stride(columns)});
  const std::string options =
      "-DFL_COLUMNS=" + std::to_string(columns) + " -DFL_GROUP_SIZE=" + std::to_string(group_size_) +
      " -DFL_CHUNK=" + std::to_string(kChunk) + " -DFL_TILE_ROWS=" + std::to_string(tile_.rows) +
      " -DFL_LANES=" + std::to_string(tile_.width) + " -DFL_TILES=" + std::to_string(tile_count) +
      " -DFL_TILES_PER_ITEM=" + std::to_string((tile_count + group_size_ - 1) / group_size_) +
      " -DFL_ROW_STRIDE=" + std::to_string(row_stride) + " -DFACELAB_LOSS_SAMPLE=" + term_.sample_symbol() +
      " -DFL_PARTS=" + std::to_string(static_cast<int>(parts_));
  const std::string source = with_loss_function(compute::kernel_source_text(kProgram), source_);
  const cl::Program* program = nullptr;
  try {
    program = &context_.program_from_source("linearize.cl+" + term_.name(), source, options);
  } catch (Error& e) {
    throw Error(ErrorKind::kKernel, "loss term '" + term_.name() + "' does not compile into the linearisation: " +
                                        e.message())
        .file(term_.info().library.string())
        .kernel(term_.sample_symbol());
  }
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(*program, "linearize", &status);
  compute::check(status, "creating kernel linearize", "linearize");
  entry_tables_[columns] = entry_table(columns);
  tile_tables_[columns] = std::move(tiles);
  return linearize_kernels_.emplace(columns, std::move(kernel)).first->second;
}

void DeviceTermKernel::set_samples(const SurfaceSamples& samples, const std::vector<std::int32_t>& triangles,
                                   int vertex_count) {
  if (samples.barycentrics.size() != 2 * samples.triangles.size())
    throw Error(ErrorKind::kUsage, "samples need 2 barycentrics each").kernel("linearize");
  const int triangle_count = static_cast<int>(triangles.size() / 3);
  for (std::int32_t t : samples.triangles)
    if (t < 0 || t >= triangle_count)
      throw Error(ErrorKind::kUsage, "sample triangle " + std::to_string(t) + " is not one of the rig's " +
                                         std::to_string(triangle_count))
          .kernel("linearize");
  if (!samples.key_visibility.empty() && samples.key_visibility.size() != samples.triangles.size())
    throw Error(ErrorKind::kUsage, std::to_string(samples.key_visibility.size()) + " key visibilities for " +
                                       std::to_string(samples.count()) + " samples")
        .kernel("linearize");
  samples_ = samples;
  vertex_count_ = vertex_count;
  compute::write(context_, sample_triangles_, sample_triangles_bytes_, samples.triangles, "the sample triangles",
                 kProgram);
  compute::write(context_, sample_barycentrics_, sample_barycentrics_bytes_, samples.barycentrics,
                 "the sample barycentrics", kProgram);
  compute::write(context_, sample_key_visibility_, sample_key_visibility_bytes_,
                 samples.key_visibility.empty() ? std::vector<float>(std::max(1, samples.count()), 1.0f)
                                                : samples.key_visibility,
                 "the samples' key visibility", kProgram);
  compute::write(context_, sample_albedo_, sample_albedo_bytes_,
                 std::vector<float>(6 * std::max(1, samples.count()), 0.0f), "the sample albedo gradients", kProgram);
  // Vertex → (sample, corner) lists in increasing order, for the albedo gather.
  std::vector<std::int32_t> offsets(vertex_count + 1, 0), entries(3 * samples.triangles.size());
  for (std::int32_t t : samples.triangles)
    for (int k = 0; k < 3; ++k) ++offsets[triangles[3 * t + k] + 1];
  for (int v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
  std::vector<std::int32_t> cursor(offsets.begin(), offsets.end() - 1);
  for (int s = 0; s < samples.count(); ++s)
    for (int k = 0; k < 3; ++k) entries[cursor[triangles[3 * samples.triangles[s] + k]]++] = (s << 2) | k;
  compute::write(context_, gather_offsets_, gather_offsets_bytes_, offsets, "the albedo gather offsets",
                 kProgram);
  compute::write(context_, gather_entries_, gather_entries_bytes_, entries, "the albedo gather lists", kProgram);
}

void DeviceTermKernel::set_plate(const PlateWindow& plate) {
  window_ = {plate.x0, plate.y0, plate.pixels.width, plate.pixels.height};
  compute::write(context_, plate_, plate_bytes_, plate.pixels.rgb, "the plate window", kProgram);
}

NormalEquations DeviceTermKernel::linearize(const DeviceFrameInputs& frame, const ColumnTable& table) {
  const int columns = table.count();
  NormalEquations out(columns);
  if (samples_.count() == 0 || columns == 0) return out;
  if (!frame.normal_derivatives || frame.vertex_count <= 0)
    throw Error(ErrorKind::kUsage, "the linearisation needs the normal derivatives of its column table")
        .kernel("linearize");
  cl::Kernel& kernel = linearize_kernel(columns);
  const int entries = upper_entries(columns);
  const int groups = (samples_.count() + samples_per_group_ - 1) / samples_per_group_;
  const auto constants = frame_constants(frame.pose, frame.camera, frame.specular, frame.key);
  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueWriteBuffer(frame_buffer_, CL_TRUE, 0, sizeof(float) * constants.size(), constants.data()),
                 "writing the frame constants", "linearize");
  compute::check(queue.enqueueWriteBuffer(light_buffer_, CL_TRUE, 0, sizeof(ShLight), frame.light.data()),
                 "writing the light", "linearize");
  compute::write(context_, column_table_, column_table_bytes_, table.columns, "the column table", kProgram);
  compute::write(context_, geometric_blocks_, geometric_blocks_bytes_, table.geometric_blocks(),
                 "the geometric column blocks", kProgram);
  compute::write(context_, tile_table_, tile_table_bytes_, tile_tables_.at(columns), "the tile table", kProgram);
  compute::reserve(context_, partial_hessian_, partial_hessian_bytes_, sizeof(float) * entries * groups,
                   "the JᵀWJ partials", "linearize");
  compute::reserve(context_, partial_gradient_, partial_gradient_bytes_, sizeof(float) * columns * groups,
                   "the JᵀWr partials", "linearize");
  compute::reserve(context_, partial_cost_, partial_cost_bytes_, sizeof(float) * 2 * groups, "the cost partials",
                   "linearize");

  const RobustLoss& robust = term_.robust();
  int arg = 0;
  kernel.setArg(arg++, sample_triangles_);
  kernel.setArg(arg++, sample_barycentrics_);
  kernel.setArg(arg++, sample_key_visibility_);
  kernel.setArg(arg++, samples_.count());
  kernel.setArg(arg++, samples_per_group_);
  kernel.setArg(arg++, *frame.triangles);
  kernel.setArg(arg++, *frame.camera_positions);
  kernel.setArg(arg++, *frame.normals);
  kernel.setArg(arg++, *frame.albedo);
  kernel.setArg(arg++, *frame.normal_derivatives);
  kernel.setArg(arg++, column_table_);
  kernel.setArg(arg++, geometric_blocks_);
  kernel.setArg(arg++, tile_table_);
  kernel.setArg(arg++, frame_buffer_);
  kernel.setArg(arg++, light_buffer_);
  kernel.setArg(arg++, params_buffer_);
  kernel.setArg(arg++, plate_);
  kernel.setArg(arg++, cl_int4{{window_[0], window_[1], window_[2], window_[3]}});
  kernel.setArg(arg++, static_cast<int>(robust.kind));
  kernel.setArg(arg++, static_cast<float>(robust.scale));
  kernel.setArg(arg++, static_cast<float>(term_.weight(level_) * weight_scale_));
  kernel.setArg(arg++, partial_hessian_);
  kernel.setArg(arg++, partial_gradient_);
  kernel.setArg(arg++, partial_cost_);
  kernel.setArg(arg++, sample_albedo_);
  cl::Event event;
  compute::check(queue.enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(std::size_t(groups) * group_size_),
                                            cl::NDRange(group_size_), nullptr, &event),
                 "enqueueing the linearisation", "linearize");
  compute::check(event.wait(), "running the linearisation", "linearize");
  last_kernel_ms_ = compute::elapsed_ms(event);

  std::vector<float> hessian(std::size_t(entries) * groups), gradient(std::size_t(columns) * groups),
      cost(2 * groups);
  compute::check(queue.enqueueReadBuffer(partial_hessian_, CL_TRUE, 0, sizeof(float) * hessian.size(), hessian.data()),
                 "reading the JᵀWJ partials", "linearize");
  compute::check(queue.enqueueReadBuffer(partial_gradient_, CL_TRUE, 0, sizeof(float) * gradient.size(), gradient.data()),
                 "reading the JᵀWr partials", "linearize");
  compute::check(queue.enqueueReadBuffer(partial_cost_, CL_TRUE, 0, sizeof(float) * cost.size(), cost.data()),
                 "reading the cost partials", "linearize");
  // The fixed-order combine in double: group by group, the same order on every run.
  const auto& pairs = entry_tables_.at(columns);
  for (int g = 0; g < groups; ++g) {
    const float* h = hessian.data() + std::size_t(g) * entries;
    for (int e = 0; e < entries; ++e) {
      const int i = pairs[2 * e], j = pairs[2 * e + 1];
      out.hessian[std::size_t(i) * columns + j] += h[e];
    }
    for (int c = 0; c < columns; ++c) out.gradient[c] += gradient[std::size_t(g) * columns + c];
    out.cost += cost[2 * g];
    out.residuals += static_cast<long>(cost[2 * g + 1]);
  }
  for (int i = 0; i < columns; ++i)
    for (int j = 0; j < i; ++j) out.hessian[std::size_t(i) * columns + j] = out.hessian[std::size_t(j) * columns + i];
  return out;
}

NormalEquations DeviceTermKernel::cost(const DeviceFrameInputs& frame) {
  NormalEquations out(0);
  if (samples_.count() == 0) return out;
  const int groups = (samples_.count() + group_size_ - 1) / group_size_;
  const auto constants = frame_constants(frame.pose, frame.camera, frame.specular, frame.key);
  const cl::CommandQueue& queue = context_.queue();
  compute::check(queue.enqueueWriteBuffer(frame_buffer_, CL_TRUE, 0, sizeof(float) * constants.size(), constants.data()),
                 "writing the frame constants", "evaluate_cost");
  compute::check(queue.enqueueWriteBuffer(light_buffer_, CL_TRUE, 0, sizeof(ShLight), frame.light.data()),
                 "writing the light", "evaluate_cost");
  compute::reserve(context_, partial_cost_, partial_cost_bytes_, sizeof(float) * 2 * groups, "the cost partials",
                   "evaluate_cost");
  const RobustLoss& robust = term_.robust();
  int arg = 0;
  cost_kernel_.setArg(arg++, sample_triangles_);
  cost_kernel_.setArg(arg++, sample_barycentrics_);
  cost_kernel_.setArg(arg++, sample_key_visibility_);
  cost_kernel_.setArg(arg++, samples_.count());
  cost_kernel_.setArg(arg++, *frame.triangles);
  cost_kernel_.setArg(arg++, *frame.camera_positions);
  cost_kernel_.setArg(arg++, *frame.normals);
  cost_kernel_.setArg(arg++, *frame.albedo);
  cost_kernel_.setArg(arg++, frame_buffer_);
  cost_kernel_.setArg(arg++, light_buffer_);
  cost_kernel_.setArg(arg++, params_buffer_);
  cost_kernel_.setArg(arg++, plate_);
  cost_kernel_.setArg(arg++, cl_int4{{window_[0], window_[1], window_[2], window_[3]}});
  cost_kernel_.setArg(arg++, static_cast<int>(robust.kind));
  cost_kernel_.setArg(arg++, static_cast<float>(robust.scale));
  cost_kernel_.setArg(arg++, static_cast<float>(term_.weight(level_) * weight_scale_));
  cost_kernel_.setArg(arg++, partial_cost_);
  cl::Event event;
  compute::check(queue.enqueueNDRangeKernel(cost_kernel_, cl::NullRange, cl::NDRange(std::size_t(groups) * group_size_),
                                            cl::NDRange(group_size_), nullptr, &event),
                 "enqueueing the cost", "evaluate_cost");
  compute::check(event.wait(), "running the cost", "evaluate_cost");
  last_kernel_ms_ = compute::elapsed_ms(event);
  std::vector<float> cost(2 * groups);
  compute::check(queue.enqueueReadBuffer(partial_cost_, CL_TRUE, 0, sizeof(float) * cost.size(), cost.data()),
                 "reading the cost partials", "evaluate_cost");
  for (int g = 0; g < groups; ++g) {
    out.cost += cost[2 * g];
    out.residuals += static_cast<long>(cost[2 * g + 1]);
  }
  return out;
}

AlbedoGradient DeviceTermKernel::albedo_gradient(int vertex_count) {
  if (vertex_count != vertex_count_)
    throw Error(ErrorKind::kUsage, "albedo gradient for " + std::to_string(vertex_count) +
                                       " vertices; the samples were set for " + std::to_string(vertex_count_))
        .kernel("albedo_gather");
  compute::reserve(context_, vertex_albedo_, vertex_albedo_bytes_, sizeof(float) * 6 * std::max(1, vertex_count),
                   "the vertex albedo gradient", "albedo_gather");
  int arg = 0;
  gather_kernel_.setArg(arg++, gather_offsets_);
  gather_kernel_.setArg(arg++, gather_entries_);
  gather_kernel_.setArg(arg++, vertex_count);
  gather_kernel_.setArg(arg++, sample_barycentrics_);
  gather_kernel_.setArg(arg++, sample_albedo_);
  gather_kernel_.setArg(arg++, vertex_albedo_);
  const std::size_t global = (std::size_t(vertex_count) + 63) / 64 * 64;
  cl::Event event;
  compute::check(context_.queue().enqueueNDRangeKernel(gather_kernel_, cl::NullRange, cl::NDRange(global),
                                                       cl::NullRange, nullptr, &event),
                 "enqueueing the albedo gather", "albedo_gather");
  compute::check(event.wait(), "running the albedo gather", "albedo_gather");
  AlbedoGradient out(6 * std::size_t(vertex_count));
  compute::check(context_.queue().enqueueReadBuffer(vertex_albedo_, CL_TRUE, 0, sizeof(float) * out.size(), out.data()),
                 "reading the albedo gradient", "albedo_gather");
  return out;
}

namespace {

// One sample through the shared header and the plugin's host function; false when it is not usable.
bool evaluate_sample(const LossTerm& term, const std::vector<float>& params, const SurfaceSamples& samples, int s,
                     const PlateWindow& plate, const TwinFrameInputs& frame, const float* constants,
                     facelab_sample& sample, facelab_sample_derivatives& d, float* r, int& count, int* vertices,
                     float* w) {
  const int t = samples.triangles[s];
  for (int k = 0; k < 3; ++k) vertices[k] = (*frame.triangles)[3 * t + k];
  const float b1 = samples.barycentrics[2 * s], b2 = samples.barycentrics[2 * s + 1];
  fl_barycentric_weights(b1, b2, w);
  const int window[4] = {plate.x0, plate.y0, plate.pixels.width, plate.pixels.height};
  count = 0;
  const float key_visibility = samples.key_visibility.empty() ? 1.0f : samples.key_visibility[s];
  if (fl_sample_setup(frame.camera_positions->data(), frame.normals->data(), frame.albedo->data(), vertices, b1, b2,
                      key_visibility, constants, plate.pixels.rgb.data(), window, &frame.light[0][0], &sample))
    count = term.sample(sample, params.data(), r, d);
  bool usable = count > 0 && count <= FACELAB_SAMPLE_MAX_RESIDUALS;
  for (int m = 0; m < count && usable; ++m) usable = std::isfinite(r[m]);
  return usable;
}

}  // namespace

NormalEquations linearize_twin(const LossTerm& term, const SurfaceSamples& samples, const PlateWindow& plate,
                               const TwinFrameInputs& frame, const ColumnTable& table,
                               AlbedoGradient* albedo_gradient, int vertex_count) {
  const int columns = table.count();
  NormalEquations out(columns);
  if (!frame.normal_derivatives ||
      frame.normal_derivatives->size() < 6 * std::size_t(frame.vertex_count) * fl_column_stride(columns))
    throw Error(ErrorKind::kUsage, "the twin's linearisation needs the normal derivatives of its column table");
  const std::vector<float> params = term.parameters();
  const auto constants = frame_constants(frame.pose, frame.camera, frame.specular, frame.key);
  if (albedo_gradient) albedo_gradient->assign(6 * std::size_t(vertex_count), 0.0f);
  const RobustLoss& robust = term.robust();
  const int kind = static_cast<int>(robust.kind);
  const float scale = static_cast<float>(robust.scale), lambda = static_cast<float>(term.weight(0));
  std::vector<double> row(columns);
  for (int s = 0; s < samples.count(); ++s) {
    facelab_sample sample;
    facelab_sample_derivatives d;
    float r[FACELAB_SAMPLE_MAX_RESIDUALS];
    int count = 0, v[3];
    float w[3];
    if (!evaluate_sample(term, params, samples, s, plate, frame, constants.data(), sample, d, r, count, v, w)) continue;
    for (int m = 0; m < count; ++m) {
      const float irls = fl_robust_weight(kind, scale, r[m]);
      const double weight = double(lambda) * irls;
      out.cost += lambda * fl_robust_cost(kind, scale, r[m]);
      ++out.residuals;
      float g[3], rotation[3], h[3];
      fl_row_header(&sample, &d, m, constants.data(), g, rotation);
      fl_normal_chain(frame.normals->data(), v, w, sample.n, d.d_n[m], h);
      for (int c = 0; c < columns; ++c) {
        const int ckind = table.columns[4 * c], index = table.columns[4 * c + 1];
        if (ckind == FL_COLUMN_ROTATION) {
          row[c] = rotation[index];
        } else if (ckind == FL_COLUMN_TRANSLATION) {
          row[c] = g[index];
        } else if (ckind == FL_COLUMN_LIGHT) {
          row[c] = d.d_light[m][index];
        } else if (ckind == FL_COLUMN_SPECULAR) {
          row[c] = d.d_specular[m];
        } else if (ckind == FL_COLUMN_KEY) {
          float key_row[FL_KEY_COLUMNS];
          fl_key_row(&d, m, constants.data(), key_row);
          row[c] = key_row[index];
        } else {
          float direction[3], turn[3];
          fl_column_directions(frame.normal_derivatives->data(), columns, c, v, w, direction, turn);
          row[c] = double(g[0]) * direction[0] + double(g[1]) * direction[1] + double(g[2]) * direction[2] +
                   (double(h[0]) * turn[0] + double(h[1]) * turn[1] + double(h[2]) * turn[2]);
        }
      }
      for (int i = 0; i < columns; ++i) {
        out.gradient[i] += weight * row[i] * r[m];
        for (int j = i; j < columns; ++j) out.hessian[std::size_t(i) * columns + j] += weight * row[i] * row[j];
      }
      if (albedo_gradient)
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 3; ++c) {
            (*albedo_gradient)[6 * v[k] + c] += static_cast<float>(w[k] * weight * r[m] * d.d_albedo[m][c]);
            (*albedo_gradient)[6 * v[k] + 3 + c] +=
                static_cast<float>(w[k] * weight * d.d_albedo[m][c] * d.d_albedo[m][c]);
          }
    }
  }
  for (int i = 0; i < columns; ++i)
    for (int j = 0; j < i; ++j) out.hessian[std::size_t(i) * columns + j] = out.hessian[std::size_t(j) * columns + i];
  return out;
}

std::vector<float> residuals_twin(const LossTerm& term, const SurfaceSamples& samples, const PlateWindow& plate,
                                  const TwinFrameInputs& frame) {
  const std::vector<float> params = term.parameters();
  const auto constants = frame_constants(frame.pose, frame.camera, frame.specular, frame.key);
  std::vector<float> out(std::size_t(FACELAB_SAMPLE_MAX_RESIDUALS) * samples.count(),
                         std::numeric_limits<float>::quiet_NaN());
  for (int s = 0; s < samples.count(); ++s) {
    facelab_sample sample;
    facelab_sample_derivatives d;
    float r[FACELAB_SAMPLE_MAX_RESIDUALS];
    int count = 0, v[3];
    float w[3];
    if (!evaluate_sample(term, params, samples, s, plate, frame, constants.data(), sample, d, r, count, v, w)) continue;
    for (int m = 0; m < count; ++m) out[std::size_t(FACELAB_SAMPLE_MAX_RESIDUALS) * s + m] = r[m];
  }
  return out;
}

}  // namespace facelab
