#include "facelab/file.h"

#include <gtest/gtest.h>

#include "facelab/error.h"
#include "support/test_support.h"

namespace facelab {
namespace fs = std::filesystem;

TEST(AtomicWrite, WritesContentAndCreatesFolders) {
  const fs::path target = test::scratch_dir() / "a" / "b" / "solution.json";
  write_file_atomic(target, "hello");
  EXPECT_EQ(read_text_file(target), "hello");
}

TEST(AtomicWrite, ReplacesExistingFileAndLeavesNoTempFiles) {
  const fs::path dir = test::scratch_dir();
  write_file_atomic(dir / "x", "first");
  write_file_atomic(dir / "x", "second");
  EXPECT_EQ(read_text_file(dir / "x"), "second");
  int files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicWrite, UnwritableFolderIsAnIoErrorNamingThePath) {
  const fs::path dir = test::scratch_dir();
  write_file_atomic(dir / "blocker", "a file where a folder should be");
  try {
    write_file_atomic(dir / "blocker" / "out.json", "x");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_NE(e.file_path().find("out.json"), std::string::npos);
  }
}

TEST(ReadFile, MissingFileIsAnIoErrorNamingThePath) {
  try {
    read_text_file("/nonexistent/facelab.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_EQ(e.file_path(), "/nonexistent/facelab.json");
  }
}

TEST(ReadFile, AFolderIsAnIoErrorNamingThePath) {
  const fs::path dir = test::scratch_dir();
  try {
    read_text_file(dir);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kIo);
    EXPECT_EQ(e.file_path(), dir.string());
    EXPECT_NE(std::string(e.what()).find("folder"), std::string::npos);
  }
}

}  // namespace facelab
