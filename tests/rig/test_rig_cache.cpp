// The compiled rig cache on a tiny rig: a second load comes from it with the same data, any change to a
// source invalidates it, and a damaged entry is never trusted but rebuilt.
#include <gtest/gtest.h>

#include <fstream>

#include "facelab/file.h"
#include "facelab/rig.h"
#include "support/test_support.h"
#include "tiny_rig.h"

namespace facelab {
namespace {
namespace fs = std::filesystem;

// Each test gets its own cache root, so that hits and misses depend on that test alone.
class RigCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratch_dir();
    cache_root_ = std::make_unique<test::ScopedCacheRoot>(dir_ / "cache");
    tiny_ = std::make_unique<test::TinyRig>(dir_ / "rig");
    rig_json_ = tiny_->write();
  }

  Rig load(RigLoadTimings* timings = nullptr) { return load_rig(rig_json_, {}, timings); }

  // Overwrites bytes of the cache entry at `offset` (from the end when negative).
  void damage_entry(long offset, const std::string& bytes) {
    const fs::path entry = rig_cache_path(rig_json_);
    std::fstream file(entry, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(offset, offset < 0 ? std::ios::end : std::ios::beg);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }

  fs::path dir_, rig_json_;
  std::unique_ptr<test::ScopedCacheRoot> cache_root_;
  std::unique_ptr<test::TinyRig> tiny_;
};

void expect_same_rig(const Rig& a, const Rig& b) {
  EXPECT_EQ(a.vertex_count, b.vertex_count);
  EXPECT_EQ(a.face_count, b.face_count);
  EXPECT_EQ(a.neutral, b.neutral);
  EXPECT_EQ(a.first_triangle, b.first_triangle);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.triangle_uvs, b.triangle_uvs);
  EXPECT_EQ(a.expression_names, b.expression_names);
  EXPECT_EQ(a.expression_deltas, b.expression_deltas);
  EXPECT_EQ(a.identity_names, b.identity_names);
  EXPECT_EQ(a.identity_deltas, b.identity_deltas);
  EXPECT_EQ(a.landmarks, b.landmarks);
  EXPECT_EQ(a.contours, b.contours);
  EXPECT_EQ(a.topology_hash, b.topology_hash);
  EXPECT_EQ(a.content_hash, b.content_hash);
}

TEST_F(RigCache, FirstLoadParsesAndWritesTheEntry) {
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
  EXPECT_TRUE(fs::exists(rig_cache_path(rig_json_)));
  EXPECT_EQ(rig_cache_path(rig_json_).parent_path(), dir_ / "cache" / "rigs");
}

TEST_F(RigCache, SecondLoadComesFromTheCacheWithTheSameData) {
  const Rig parsed = load();
  RigLoadTimings timings;
  const Rig cached = load(&timings);
  EXPECT_TRUE(timings.from_cache);
  expect_same_rig(parsed, cached);
}

TEST_F(RigCache, LoadWithoutCacheNeitherReadsNorWritesIt) {
  RigLoadOptions options;
  options.use_cache = false;
  RigLoadTimings timings;
  load_rig(rig_json_, options, &timings);
  EXPECT_FALSE(timings.from_cache);
  EXPECT_FALSE(fs::exists(rig_cache_path(rig_json_)));
}

TEST_F(RigCache, CompileRigWritesTheEntryWhereRigCachePathSays) {
  EXPECT_EQ(compile_rig(rig_json_), rig_cache_path(rig_json_));
  RigLoadTimings timings;
  load(&timings);
  EXPECT_TRUE(timings.from_cache);
}

TEST_F(RigCache, IdentityModesGetTheirOwnEntry) {
  RigLoadOptions one_mode;
  one_mode.identity_modes = 1;
  EXPECT_NE(rig_cache_path(rig_json_, one_mode), rig_cache_path(rig_json_));
}

TEST_F(RigCache, TouchedTargetInvalidatesTheEntry) {
  load();
  const fs::path target = tiny_->file("blink.obj");
  fs::last_write_time(target, fs::last_write_time(target) + std::chrono::seconds(5));
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
}

TEST_F(RigCache, EditedTargetIsReadAfresh) {
  const Rig before = load();
  const fs::path target = tiny_->file("blink.obj");
  write_file_atomic(target, test::tiny_obj(3));
  fs::last_write_time(target, fs::last_write_time(target) + std::chrono::seconds(5));
  const Rig after = load();
  EXPECT_FLOAT_EQ(after.expression_deltas[1 * 5 * 3], 3.0f);
  EXPECT_NE(after.content_hash, before.content_hash);
  EXPECT_EQ(after.topology_hash, before.topology_hash);
}

TEST_F(RigCache, TouchedRigJsonInvalidatesTheEntry) {
  load();
  fs::last_write_time(rig_json_, fs::last_write_time(rig_json_) + std::chrono::seconds(5));
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
}

TEST_F(RigCache, CorruptedEntryIsRebuilt) {
  const Rig parsed = load();
  damage_entry(-8, std::string(8, '\x5a'));
  RigLoadTimings timings;
  const Rig rebuilt = load(&timings);
  EXPECT_FALSE(timings.from_cache);
  expect_same_rig(parsed, rebuilt);
  load(&timings);
  EXPECT_TRUE(timings.from_cache);
}

TEST_F(RigCache, TruncatedEntryIsRebuilt) {
  load();
  const fs::path entry = rig_cache_path(rig_json_);
  fs::resize_file(entry, fs::file_size(entry) - 4);
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
}

TEST_F(RigCache, EntryOfAnotherCacheVersionIsRebuilt) {
  load();
  damage_entry(8, std::string("\xff\xff\xff\x7f", 4));  // the version field after the 8-byte magic
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
}

TEST_F(RigCache, ForeignFileInPlaceOfTheEntryIsRebuilt) {
  load();
  write_file_atomic(rig_cache_path(rig_json_), "not a rig cache entry");
  RigLoadTimings timings;
  load(&timings);
  EXPECT_FALSE(timings.from_cache);
}

TEST_F(RigCache, UnwritableCacheStillLoadsTheRig) {
  write_file_atomic(dir_ / "cache" / "rigs", "a file where the cache folder should be");
  RigLoadTimings timings;
  const Rig rig = load(&timings);
  EXPECT_FALSE(timings.from_cache);
  EXPECT_EQ(rig.vertex_count, 5);
}

}  // namespace
}  // namespace facelab
