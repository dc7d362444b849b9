#include "facelab/rig.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <set>
#include <thread>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/hash.h"
#include "facelab/json.h"
#include "facelab/log.h"
#include "manifold_check.h"
#include "obj_reader.h"
#include "rig_cache.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point since) {
  return std::chrono::duration<double, std::milli>(Clock::now() - since).count();
}

// A shape target: its name, its OBJ and the rig.json key that names the OBJ (for errors).
struct ShapeSource {
  std::string name;
  fs::path file;
  std::string key;
};

// What rig.json says, before any mesh is read. `identity` holds only the modes to load.
struct RigDescription {
  Rig rig;  // name, units, source, materials, names, identity prior, landmarks, regions, contours
  fs::path neutral;
  std::vector<ShapeSource> expressions, identity;
  std::uint64_t cache_key = 0;
};

fs::path resolve(const fs::path& folder, const std::string& file) {
  return (folder / file).lexically_normal();
}

std::vector<ShapeSource> read_shapes(const json::Object& parent, const std::string& key,
                                     const fs::path& folder) {
  std::vector<ShapeSource> shapes;
  std::set<std::string> names;
  for (const json::Object& entry : parent.objects(key)) {
    entry.warn_unknown({"name", "file"});
    ShapeSource shape{entry.get<std::string>("name"), resolve(folder, entry.get<std::string>("file")),
                      entry.key_path("file")};
    if (!names.insert(shape.name).second)
      throw Error(ErrorKind::kValidation, "duplicate name '" + shape.name + "'")
          .file(entry.file())
          .key(entry.key_path("name"));
    shapes.push_back(std::move(shape));
  }
  return shapes;
}

void read_axes(const json::Object& root) {
  const auto axes = root.optional_object("axes");
  if (!axes) return;
  axes->warn_unknown({"up", "forward"});
  // Rig space is fixed by DESIGN.md §4; a rig in other axes must be converted when it is exported.
  if (axes->get<std::string>("up") != "+y") throw axes->error("up", "only \"+y\" is supported");
  if (axes->get<std::string>("forward") != "+z") throw axes->error("forward", "only \"+z\" is supported");
}

void read_identity(const json::Object& root, const fs::path& folder, int modes_to_load, RigDescription& d) {
  const auto identity = root.optional_object("identity");
  const std::string file = root.file();
  if (!identity) {
    if (modes_to_load > 0)
      throw Error(ErrorKind::kUsage, "asked for " + std::to_string(modes_to_load) +
                                         " identity modes; the rig has no identity basis")
          .file(file)
          .key("identity");
    return;
  }
  identity->warn_unknown({"modes", "weight_stddev", "solver_modes"});
  std::vector<ShapeSource> modes = read_shapes(*identity, "modes", folder);
  const int available = static_cast<int>(modes.size());
  const auto stddev = identity->get<float>("weight_stddev");
  if (!(stddev > 0)) throw identity->error("weight_stddev", "must be positive");
  const int solver_modes = identity->get_or<int>("solver_modes", available);
  if (solver_modes < 0) throw identity->error("solver_modes", "must not be negative");
  if (solver_modes > available)
    throw Error(ErrorKind::kValidation, "is " + std::to_string(solver_modes) + " but the rig has only " +
                                            std::to_string(available) + " modes")
        .file(file)
        .key(identity->key_path("solver_modes"));
  if (modes_to_load > available)
    throw Error(ErrorKind::kUsage, "asked for " + std::to_string(modes_to_load) +
                                       " identity modes; the rig has " + std::to_string(available))
        .file(file)
        .key(identity->key_path("modes"));
  if (modes_to_load >= 0) modes.resize(static_cast<std::size_t>(modes_to_load));
  d.rig.identity_weight_stddev = stddev;
  d.rig.identity_solver_modes = std::min(solver_modes, static_cast<int>(modes.size()));
  d.identity = std::move(modes);
}

void read_landmarks_regions_contours(const json::Object& root, Rig& rig) {
  if (const auto landmarks = root.optional_object("landmarks"))
    for (const auto& item : landmarks->value().items())
      rig.landmarks[item.key()] = landmarks->get<std::vector<int>>(item.key());

  if (const auto regions = root.optional_object("regions"))
    for (const auto& item : regions->value().items()) {
      const json::Object r = regions->object(item.key());
      r.warn_unknown({"vertices", "faces"});
      RigRegion region;
      const auto vertices = r.get<std::vector<int>>("vertices");
      if (r.has("faces")) {
        const auto faces = r.get<std::vector<int>>("faces");
        if (vertices.size() != 2 || vertices[0] > vertices[1])
          throw r.error("vertices", "expected an inclusive range [first, last] (a region with faces)");
        if (faces.size() != 2 || faces[0] > faces[1])
          throw r.error("faces", "expected an inclusive range [first, last]");
        region.first_vertex = vertices[0];
        region.last_vertex = vertices[1];
        region.first_face = faces[0];
        region.last_face = faces[1];
      } else {
        region.vertex_list = vertices;
      }
      rig.regions[item.key()] = std::move(region);
    }

  if (const auto contours = root.optional_object("contours"))
    for (const auto& item : contours->value().items())
      rig.contours[item.key()] = contours->get<std::vector<std::vector<int>>>(item.key());
}

// Size and modification time of one source: a changed file changes the cache key. A missing file is
// Error(kIo) naming it, before anything slow has started.
void stamp_source(Hasher& key, const fs::path& path, const std::string& json_key) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  const auto mtime = ec ? fs::file_time_type() : fs::last_write_time(path, ec);
  if (ec) throw Error(ErrorKind::kIo, "cannot read: " + ec.message()).file(path.string()).key(json_key);
  key.text(path.string()).value(static_cast<std::uint64_t>(size)).value(mtime.time_since_epoch().count());
}

RigDescription read_description(const fs::path& rig_json, const RigLoadOptions& options) {
  if (options.identity_modes < -1)
    throw Error(ErrorKind::kUsage, "identity_modes must be -1 (all) or a count").file(rig_json.string());
  const fs::path source = fs::absolute(rig_json).lexically_normal();
  const fs::path folder = source.parent_path();
  const std::string file = source.string();
  const json::Value doc = json::parse_file(source);
  json::expect_format(doc, file, "facelab.rig", 1);
  const json::Object root(doc, file);
  root.warn_unknown({"format", "name", "units", "axes", "neutral", "materials", "expressions", "identity",
                     "correctives", "landmarks", "regions", "contours"});

  RigDescription d;
  d.rig.source = source;
  d.rig.name = root.get<std::string>("name");
  d.rig.units = root.get<std::string>("units");
  read_axes(root);
  d.neutral = resolve(folder, root.get<std::string>("neutral"));
  if (const auto materials = root.get_optional<std::string>("materials"))
    d.rig.materials = resolve(folder, *materials);
  d.expressions = read_shapes(root, "expressions", folder);
  read_identity(root, folder, options.identity_modes, d);
  // DESIGN.md §5 defines correctives, but rig evaluation (kernel and twin) does not apply them yet:
  // loading such a rig without them would silently give wrong shapes.
  if (root.has("correctives") && !root.raw("correctives").empty())
    throw root.error("correctives", "correctives not supported yet");
  read_landmarks_regions_contours(root, d.rig);

  for (const ShapeSource& s : d.expressions) d.rig.expression_names.push_back(s.name);
  for (const ShapeSource& s : d.identity) d.rig.identity_names.push_back(s.name);

  Hasher key;
  key.text("facelab.rig cache key").text(file).value(static_cast<std::int32_t>(d.identity.size()));
  stamp_source(key, source, "");
  stamp_source(key, d.neutral, "neutral");
  for (const ShapeSource& s : d.expressions) stamp_source(key, s.file, s.key);
  for (const ShapeSource& s : d.identity) stamp_source(key, s.file, s.key);
  d.cache_key = key.digest();
  return d;
}

fs::path cache_path_for(const RigDescription& d) {
  return cache_root() / "rigs" / (to_hex(d.cache_key) + ".rig");
}

// Faces become triangle fans from their first corner: quad (a,b,c,d) → (a,b,c),(a,c,d) (DESIGN.md §8).
void set_topology(const rig_obj::ObjMesh& obj, Rig& rig) {
  rig.vertex_count = obj.vertex_count();
  rig.neutral = obj.positions;
  rig.face_count = obj.face_count();
  rig.uvs = obj.uvs;
  rig.first_triangle.assign(1, 0);
  rig.triangles.clear();
  rig.triangle_uvs.clear();
  for (int f = 0; f < obj.face_count(); ++f) {
    const int first = obj.face_starts[f], end = obj.face_starts[f + 1];
    for (int c = first + 1; c + 1 < end; ++c) {
      rig.triangles.insert(rig.triangles.end(),
                           {obj.corner_vertices[first], obj.corner_vertices[c], obj.corner_vertices[c + 1]});
      rig.triangle_uvs.insert(rig.triangle_uvs.end(),
                              {obj.corner_uvs[first], obj.corner_uvs[c], obj.corner_uvs[c + 1]});
    }
    rig.first_triangle.push_back(rig.first_triangle.back() + (end - first - 2));
  }
}

struct TargetJob {
  const ShapeSource* shape;
  float* deltas;  // vertex_count × 3
};

// Parses every target into its delta against the neutral. Files are independent, so they are spread
// over the cores; the first failing file in rig.json order is reported, whichever thread found it.
void read_targets(const std::vector<TargetJob>& jobs, const rig_obj::ObjMesh& neutral) {
  const std::size_t values = neutral.positions.size();
  std::vector<std::exception_ptr> failures(jobs.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < jobs.size();) {
      try {
        float* d = jobs[i].deltas;
        rig_obj::read_target_positions(jobs[i].shape->file, jobs[i].shape->key, neutral, d);
        for (std::size_t k = 0; k < values; ++k) d[k] -= neutral.positions[k];
      } catch (...) {
        failures[i] = std::current_exception();
      }
    }
  };
  const std::size_t threads =
      std::min<std::size_t>(std::max(1u, std::thread::hardware_concurrency()), jobs.size());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  for (const std::exception_ptr& failure : failures)
    if (failure) std::rethrow_exception(failure);
}

template <typename T>
void hash_array(Hasher& h, const std::vector<T>& values) {
  h.value(static_cast<std::uint64_t>(values.size())).bytes(values.data(), values.size() * sizeof(T));
}

void set_hashes(Rig& rig) {
  Hasher topology;
  topology.text("facelab.rig topology");
  hash_array(topology, rig.first_triangle);
  hash_array(topology, rig.triangles);
  hash_array(topology, rig.triangle_uvs);
  rig.topology_hash = topology.hex();

  Hasher content;
  content.text("facelab.rig content").text(rig.topology_hash).value(rig.vertex_count);
  hash_array(content, rig.neutral);
  hash_array(content, rig.uvs);
  for (const std::string& name : rig.expression_names) content.text(name);
  hash_array(content, rig.expression_deltas);
  for (const std::string& name : rig.identity_names) content.text(name);
  hash_array(content, rig.identity_deltas);
  rig.content_hash = content.hex();
}

void parse_meshes(const RigDescription& d, Rig& rig, RigLoadTimings& timings) {
  const std::size_t targets = d.expressions.size() + d.identity.size();
  log::info("rig '", rig.name, "': parsing the neutral and ", targets, " OBJ targets ...");
  const auto start = Clock::now();
  // The neutral is read by our own parser, not OpenMesh's OBJ reader: OpenMesh keeps texture
  // coordinates per halfedge by value and loses the vt ids the rig keeps (ICT: 28,911 vt for 26,719 v),
  // and its importer drops faces with a repeated corner and duplicates the vertices of non-manifold
  // faces, which would renumber vertices and triangles. OpenMesh only checks the faces afterwards.
  auto t = Clock::now();
  const rig_obj::ObjMesh neutral = rig_obj::read_obj(d.neutral, "neutral");
  set_topology(neutral, rig);
  timings.neutral_ms = elapsed_ms(t);

  t = Clock::now();
  const rig_obj::ManifoldReport manifold = rig_obj::check_manifold(neutral);
  timings.topology_check_ms = elapsed_ms(t);
  if (manifold.rejected_faces > 0)
    log::warning(d.neutral.string(), ": ", manifold.rejected_faces, " faces are not manifold (first: face ",
                 manifold.first_rejected, "); vertex normals next to them may be wrong");

  t = Clock::now();
  const std::size_t shape_values = neutral.positions.size();
  rig.expression_deltas.assign(d.expressions.size() * shape_values, 0.0f);
  rig.identity_deltas.assign(d.identity.size() * shape_values, 0.0f);
  std::vector<TargetJob> jobs;
  for (std::size_t i = 0; i < d.expressions.size(); ++i)
    jobs.push_back({&d.expressions[i], rig.expression_deltas.data() + i * shape_values});
  for (std::size_t i = 0; i < d.identity.size(); ++i)
    jobs.push_back({&d.identity[i], rig.identity_deltas.data() + i * shape_values});
  read_targets(jobs, neutral);
  timings.targets_ms = elapsed_ms(t);

  t = Clock::now();
  set_hashes(rig);
  timings.hashes_ms = elapsed_ms(t);
  log::info("rig '", rig.name, "': parsed ", targets + 1, " OBJs in ", std::round(elapsed_ms(start)) / 1000.0,
            " s");
}

void check_ids(const std::vector<int>& ids, int count, const Rig& rig, const std::string& key,
               const char* what) {
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (ids[i] < 0 || ids[i] >= count)
      throw Error(ErrorKind::kValidation, std::string(what) + " " + std::to_string(ids[i]) +
                                              " is out of range (the rig has " + std::to_string(count) + ")")
          .file(rig.source.string())
          .key(key + "[" + std::to_string(i) + "]");
}

void validate_indices(const Rig& rig) {
  for (const auto& [name, ids] : rig.landmarks)
    check_ids(ids, rig.vertex_count, rig, "landmarks." + name, "vertex");
  for (const auto& [name, region] : rig.regions) {
    const std::string key = "regions." + name;
    if (!region.vertex_list.empty() || region.last_face < region.first_face) {
      check_ids(region.vertex_list, rig.vertex_count, rig, key + ".vertices", "vertex");
      continue;
    }
    check_ids({region.first_vertex, region.last_vertex}, rig.vertex_count, rig, key + ".vertices", "vertex");
    check_ids({region.first_face, region.last_face}, rig.face_count, rig, key + ".faces", "face");
  }
  for (const auto& [name, lists] : rig.contours)
    for (std::size_t k = 0; k < lists.size(); ++k)
      check_ids(lists[k], rig.vertex_count, rig, "contours." + name + "[" + std::to_string(k) + "]",
                "vertex");
}

// kUse: read the entry, write it on a miss (a failed write only warns). kIgnore: parse, touch no cache
// (use_cache off). kRebuild: parse and write, and a failed write is the error (compile_rig).
enum class CachePolicy { kUse, kIgnore, kRebuild };

Rig load(const fs::path& rig_json, const RigLoadOptions& options, CachePolicy policy, RigLoadTimings& timings,
         fs::path& cache) {
  const auto start = Clock::now();
  timings = RigLoadTimings();
  RigDescription d = read_description(rig_json, options);
  Rig rig = std::move(d.rig);
  cache = cache_path_for(d);
  timings.description_ms = elapsed_ms(start);

  if (policy == CachePolicy::kUse) {
    const auto t = Clock::now();
    timings.from_cache = rig_cache::read(cache, d.cache_key, rig);
    timings.cache_ms = elapsed_ms(t);
  }
  if (timings.from_cache) {
    log::debug("rig '", rig.name, "': compiled cache hit ", cache.string());
    validate_indices(rig);
  } else {
    parse_meshes(d, rig, timings);
    validate_indices(rig);
    if (policy != CachePolicy::kIgnore) {
      const auto t = Clock::now();
      try {
        rig_cache::write(cache, d.cache_key, rig);
      } catch (const Error& e) {
        if (policy == CachePolicy::kRebuild) throw;
        log::warning("rig '", rig.name, "': compiled cache not written (loads will parse again): ", e.what());
      }
      timings.cache_ms = elapsed_ms(t);
    }
  }
  timings.total_ms = elapsed_ms(start);
  return rig;
}

}  // namespace

int Rig::solve_identity_modes(std::size_t known) const {
  const int solver = identity_solver_modes > 0 ? std::min(identity_solver_modes, identity_count()) : identity_count();
  return std::clamp(static_cast<int>(known), solver, identity_count());
}

int Rig::expression_index(const std::string& name) const {
  const auto it = std::find(expression_names.begin(), expression_names.end(), name);
  return it == expression_names.end() ? -1 : static_cast<int>(it - expression_names.begin());
}

const RigRegion& Rig::region(const std::string& name) const {
  const auto it = regions.find(name);
  if (it == regions.end())
    throw Error(ErrorKind::kValidation, "the rig has no region '" + name + "'")
        .file(source.string())
        .key("regions." + name);
  return it->second;
}

Rig load_rig(const fs::path& rig_json, const RigLoadOptions& options, RigLoadTimings* timings) {
  RigLoadTimings local;
  fs::path cache;
  return load(rig_json, options, options.use_cache ? CachePolicy::kUse : CachePolicy::kIgnore,
              timings ? *timings : local, cache);
}

fs::path compile_rig(const fs::path& rig_json, const RigLoadOptions& options) {
  RigLoadTimings timings;
  fs::path cache;
  load(rig_json, options, CachePolicy::kRebuild, timings, cache);
  return cache;
}

fs::path rig_cache_path(const fs::path& rig_json, const RigLoadOptions& options) {
  return cache_path_for(read_description(rig_json, options));
}

}  // namespace facelab
