#include "obj_reader.h"

#include <charconv>
#include <cstring>
#include <string_view>

#include "facelab/error.h"
#include "facelab/file.h"

namespace facelab::rig_obj {
namespace fs = std::filesystem;

namespace {

enum class Statement { kVertex, kUv, kFace, kOther };

// One line without its end of line ("\n" or "\r\n") and without leading blanks.
struct Line {
  const char* begin = nullptr;
  const char* end = nullptr;
  int number = 0;
  Statement statement = Statement::kOther;
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

const char* skip_blanks(const char* p, const char* end) {
  while (p < end && is_blank(*p)) ++p;
  return p;
}

class LineScanner {
 public:
  explicit LineScanner(std::string_view text) : p_(text.data()), end_(text.data() + text.size()) {}

  bool next(Line& line) {
    if (p_ >= end_) return false;
    const auto* newline =
        static_cast<const char*>(std::memchr(p_, '\n', static_cast<std::size_t>(end_ - p_)));
    const char* stop = newline ? newline : end_;
    line.begin = skip_blanks(p_, stop);
    line.end = (stop > line.begin && stop[-1] == '\r') ? stop - 1 : stop;
    line.number = ++number_;
    line.statement = classify(line.begin, line.end);
    p_ = newline ? newline + 1 : end_;
    return true;
  }

 private:
  static Statement classify(const char* p, const char* end) {
    const std::size_t n = static_cast<std::size_t>(end - p);
    if (n >= 2 && p[0] == 'v' && is_blank(p[1])) return Statement::kVertex;
    if (n >= 3 && p[0] == 'v' && p[1] == 't' && is_blank(p[2])) return Statement::kUv;
    if (n >= 2 && p[0] == 'f' && is_blank(p[1])) return Statement::kFace;
    return Statement::kOther;
  }

  const char* p_;
  const char* end_;
  int number_ = 0;
};

Error line_error(ErrorKind kind, const fs::path& path, const std::string& key, int line,
                 const std::string& message) {
  return Error(kind, "line " + std::to_string(line) + ": " + message).file(path.string()).key(key);
}

// Parses `count` numbers after the statement's keyword; anything after them (a w, vertex colours) is
// ignored. Parsed as double, since from_chars<float> rejects denormals that exporters do write.
bool parse_numbers(const Line& line, std::size_t keyword_length, float* out, int count) {
  const char* p = line.begin + keyword_length;
  for (int i = 0; i < count; ++i) {
    p = skip_blanks(p, line.end);
    if (p < line.end && *p == '+') ++p;
    double value = 0;
    const auto [next, ec] = std::from_chars(p, line.end, value);
    if (ec != std::errc() || (next < line.end && !is_blank(*next))) return false;
    out[i] = static_cast<float>(value);
    p = next;
  }
  return true;
}

std::string read_named(const fs::path& path, const std::string& key) {
  try {
    return read_text_file(path);
  } catch (Error& e) {
    e.key(key);
    throw;
  }
}

// A face corner's id: OBJ ids are 1-based, negative ones count back from the last element read so far.
bool resolve(int id, int count_so_far, std::int32_t& out) {
  if (id == 0) return false;
  out = id > 0 ? id - 1 : count_so_far + id;
  return out >= 0;
}

void parse_face(const Line& line, const fs::path& path, const std::string& key, int vertices_so_far,
                int uvs_so_far, ObjMesh& mesh) {
  const char* p = line.begin + 1;
  int corners = 0;
  while (true) {
    p = skip_blanks(p, line.end);
    if (p == line.end) break;
    int vertex = 0, uv = 0, normal = 0;
    auto r = std::from_chars(p, line.end, vertex);
    bool ok = r.ec == std::errc();
    bool has_uv = false;
    if (ok && r.ptr < line.end && *r.ptr == '/') {
      ++r.ptr;
      if (r.ptr < line.end && *r.ptr != '/') {
        r = std::from_chars(r.ptr, line.end, uv);
        ok = r.ec == std::errc();
        has_uv = ok;
      }
      if (ok && r.ptr < line.end && *r.ptr == '/') {
        r = std::from_chars(r.ptr + 1, line.end, normal);
        ok = r.ec == std::errc();
      }
    }
    if (!ok || (r.ptr < line.end && !is_blank(*r.ptr)))
      throw line_error(ErrorKind::kParse, path, key, line.number, "malformed face corner");
    if (!has_uv)
      throw line_error(ErrorKind::kFormat, path, key, line.number,
                       "face corner without a texture coordinate: rigs need a uv on every corner");
    std::int32_t v = 0, t = 0;
    if (!resolve(vertex, vertices_so_far, v) || !resolve(uv, uvs_so_far, t))
      throw line_error(ErrorKind::kFormat, path, key, line.number, "invalid vertex or uv id in a face");
    mesh.corner_vertices.push_back(v);
    mesh.corner_uvs.push_back(t);
    p = r.ptr;
    ++corners;
  }
  if (corners < 3)
    throw line_error(ErrorKind::kFormat, path, key, line.number, "a face needs at least 3 corners");
  mesh.face_starts.push_back(static_cast<std::int32_t>(mesh.corner_vertices.size()));
}

}  // namespace

ObjMesh read_obj(const fs::path& path, const std::string& key) {
  const std::string text = read_named(path, key);
  ObjMesh mesh;
  mesh.face_starts.push_back(0);
  int last_face_line = 0;
  LineScanner scanner(text);
  for (Line line; scanner.next(line);) {
    switch (line.statement) {
      case Statement::kVertex: {
        float xyz[3];
        if (!parse_numbers(line, 1, xyz, 3))
          throw line_error(ErrorKind::kParse, path, key, line.number, "malformed vertex");
        mesh.positions.insert(mesh.positions.end(), xyz, xyz + 3);
        break;
      }
      case Statement::kUv: {
        float uv[2];
        if (!parse_numbers(line, 2, uv, 2))
          throw line_error(ErrorKind::kParse, path, key, line.number, "malformed texture coordinate");
        mesh.uvs.insert(mesh.uvs.end(), uv, uv + 2);
        mesh.topology_lines.append(line.begin, line.end).push_back('\n');
        break;
      }
      case Statement::kFace:
        parse_face(line, path, key, mesh.vertex_count(), static_cast<int>(mesh.uvs.size() / 2), mesh);
        mesh.topology_lines.append(line.begin, line.end).push_back('\n');
        last_face_line = line.number;
        break;
      case Statement::kOther:
        break;
    }
  }
  if (mesh.positions.empty())
    throw Error(ErrorKind::kFormat, "the OBJ has no vertices").file(path.string()).key(key);
  if (mesh.face_count() == 0)
    throw Error(ErrorKind::kFormat, "the OBJ has no faces").file(path.string()).key(key);
  const int uv_count = static_cast<int>(mesh.uvs.size() / 2);
  for (std::size_t i = 0; i < mesh.corner_vertices.size(); ++i)
    if (mesh.corner_vertices[i] >= mesh.vertex_count() || mesh.corner_uvs[i] >= uv_count)
      throw Error(ErrorKind::kFormat, "a face names a vertex or uv beyond the " +
                                          std::to_string(mesh.vertex_count()) + " vertices and " +
                                          std::to_string(uv_count) + " uvs of the file (last face on line " +
                                          std::to_string(last_face_line) + ")")
          .file(path.string())
          .key(key);
  return mesh;
}

void read_target_positions(const fs::path& path, const std::string& key, const ObjMesh& neutral,
                           float* positions) {
  const std::string text = read_named(path, key);
  const std::string& topology = neutral.topology_lines;
  const int expected = neutral.vertex_count();
  int vertices = 0;
  std::size_t matched = 0;  // bytes of the neutral's topology lines repeated so far
  LineScanner scanner(text);
  for (Line line; scanner.next(line);) {
    if (line.statement == Statement::kVertex) {
      if (vertices < expected && !parse_numbers(line, 1, positions + 3 * vertices, 3))
        throw line_error(ErrorKind::kParse, path, key, line.number, "malformed vertex");
      ++vertices;
    } else if (line.statement == Statement::kUv || line.statement == Statement::kFace) {
      const std::size_t length = static_cast<std::size_t>(line.end - line.begin);
      if (matched + length >= topology.size() || topology[matched + length] != '\n' ||
          std::memcmp(topology.data() + matched, line.begin, length) != 0)
        throw line_error(ErrorKind::kValidation, path, key, line.number,
                         "its faces or uvs differ from the neutral's (a target must repeat the neutral's "
                         "f and vt lines; only its v positions may differ)");
      matched += length + 1;
    }
  }
  if (vertices != expected)
    throw Error(ErrorKind::kValidation,
                "has " + std::to_string(vertices) + " vertices, the neutral has " + std::to_string(expected))
        .file(path.string())
        .key(key);
  if (matched != topology.size())
    throw Error(ErrorKind::kValidation, "ends before repeating all of the neutral's faces and uvs")
        .file(path.string())
        .key(key);
}

}  // namespace facelab::rig_obj
