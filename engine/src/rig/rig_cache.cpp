#include "rig_cache.h"

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "facelab/error.h"
#include "facelab/file.h"
#include "facelab/log.h"

namespace facelab::rig_cache {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'F', 'L', 'R', 'I', 'G', 'B', 'I', 'N'};
// Bump whenever the layout below or the meaning of any array changes: older entries are then rebuilt.
constexpr std::uint32_t kVersion = 1;

struct Header {
  char magic[8];
  std::uint32_t version;
  std::uint32_t header_size;
  std::uint64_t key;
  std::int32_t vertex_count, face_count, triangle_count, uv_count, expression_count, identity_count;
  char topology_hash[16];
  char content_hash[16];
  std::uint64_t payload_checksum;
};
static_assert(sizeof(Header) == 88, "the cache header must have no padding");

// FNV-1a over 64-bit words: eight times fewer multiplies than Hasher's byte loop on ~50 MB, which
// matters on every cached load. Each step is a bijection of the state, so any changed word changes the
// result: it catches truncation and bit rot (it is no defence against deliberate tampering).
class Checksum {
 public:
  void add(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    std::uint64_t h = state_;
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, p + i, 8);
      h = (h ^ word) * 0x100000001b3ull;
    }
    for (; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
    state_ = h;
  }
  std::uint64_t digest() const { return state_; }

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

// The payload arrays in file order; one list so that reading, writing and checksumming cannot disagree.
template <typename RigT, typename Visit>
void for_each_array(RigT& rig, Visit&& visit) {
  visit(rig.neutral);
  visit(rig.first_triangle);
  visit(rig.triangles);
  visit(rig.uvs);
  visit(rig.triangle_uvs);
  visit(rig.expression_deltas);
  visit(rig.identity_deltas);
}

// The size of the arrays of `for_each_array` as the header's counts imply.
std::size_t payload_bytes(const Header& h) {
  const std::size_t shape = std::size_t(h.vertex_count) * 3 * sizeof(float);
  return shape + std::size_t(h.face_count + 1) * 4 + std::size_t(h.triangle_count) * 3 * 4 * 2 +
         std::size_t(h.uv_count) * 2 * sizeof(float) +
         shape * std::size_t(h.expression_count + h.identity_count);
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

bool reject(const fs::path& path, const std::string& why) {
  log::warning(path.string(), ": compiled rig cache ignored and rebuilt: ", why);
  return false;
}

}  // namespace

bool read(const fs::path& path, std::uint64_t key, Rig& rig) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    log::debug(path.string(), ": no compiled rig cache entry");
    return false;
  }
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  Header h{};
  if (ec || size < sizeof(Header) || std::fread(&h, sizeof h, 1, file.get()) != 1)
    return reject(path, "shorter than its header");
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) return reject(path, "not a FaceLab rig cache entry");
  if (h.version != kVersion || h.header_size != sizeof(Header))
    return reject(path, "written by cache version " + std::to_string(h.version) + ", this FaceLab writes " +
                            std::to_string(kVersion));
  if (h.key != key) return reject(path, "written for other sources (key mismatch)");
  if (h.expression_count != rig.expression_count() || h.identity_count != rig.identity_count())
    return reject(path, "its shape counts differ from rig.json's");
  if (h.vertex_count <= 0 || h.face_count <= 0 || h.triangle_count < h.face_count || h.uv_count < 0)
    return reject(path, "implausible counts in its header");
  if (size != sizeof(Header) + payload_bytes(h)) return reject(path, "truncated or padded (size mismatch)");

  Rig loaded;
  loaded.neutral.resize(std::size_t(h.vertex_count) * 3);
  loaded.first_triangle.resize(std::size_t(h.face_count) + 1);
  loaded.triangles.resize(std::size_t(h.triangle_count) * 3);
  loaded.uvs.resize(std::size_t(h.uv_count) * 2);
  loaded.triangle_uvs.resize(std::size_t(h.triangle_count) * 3);
  loaded.expression_deltas.resize(std::size_t(h.expression_count) * h.vertex_count * 3);
  loaded.identity_deltas.resize(std::size_t(h.identity_count) * h.vertex_count * 3);
  bool complete = true;
  Checksum checksum;
  for_each_array(loaded, [&](auto& array) {
    const std::size_t bytes = array.size() * sizeof(array[0]);
    complete = complete && std::fread(array.data(), 1, bytes, file.get()) == bytes;
    checksum.add(array.data(), bytes);
  });
  if (!complete) return reject(path, "read failed");
  if (checksum.digest() != h.payload_checksum) return reject(path, "checksum mismatch (corrupt)");

  rig.vertex_count = h.vertex_count;
  rig.face_count = h.face_count;
  rig.neutral = std::move(loaded.neutral);
  rig.first_triangle = std::move(loaded.first_triangle);
  rig.triangles = std::move(loaded.triangles);
  rig.uvs = std::move(loaded.uvs);
  rig.triangle_uvs = std::move(loaded.triangle_uvs);
  rig.expression_deltas = std::move(loaded.expression_deltas);
  rig.identity_deltas = std::move(loaded.identity_deltas);
  rig.topology_hash.assign(h.topology_hash, sizeof h.topology_hash);
  rig.content_hash.assign(h.content_hash, sizeof h.content_hash);
  return true;
}

void write(const fs::path& path, std::uint64_t key, const Rig& rig) {
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kVersion;
  h.header_size = sizeof(Header);
  h.key = key;
  h.vertex_count = rig.vertex_count;
  h.face_count = rig.face_count;
  h.triangle_count = rig.triangle_count();
  h.uv_count = static_cast<std::int32_t>(rig.uvs.size() / 2);
  h.expression_count = rig.expression_count();
  h.identity_count = rig.identity_count();
  if (rig.topology_hash.size() != sizeof h.topology_hash || rig.content_hash.size() != sizeof h.content_hash)
    throw Error(ErrorKind::kInternal, "rig hashes must be 16 hex digits").file(path.string());
  std::memcpy(h.topology_hash, rig.topology_hash.data(), sizeof h.topology_hash);
  std::memcpy(h.content_hash, rig.content_hash.data(), sizeof h.content_hash);

  std::string bytes(sizeof(Header), '\0');
  bytes.reserve(sizeof(Header) + payload_bytes(h));
  Checksum checksum;
  for_each_array(rig, [&](const auto& array) {
    const std::size_t n = array.size() * sizeof(array[0]);
    bytes.append(reinterpret_cast<const char*>(array.data()), n);
    checksum.add(array.data(), n);
  });
  h.payload_checksum = checksum.digest();
  std::memcpy(bytes.data(), &h, sizeof h);
  write_file_atomic(path, bytes);
}

}  // namespace facelab::rig_cache
