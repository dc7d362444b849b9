#include "facelab/file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "facelab/error.h"

namespace facelab {
namespace fs = std::filesystem;

namespace {

template <typename Container>
Container read_whole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kIo, std::string("cannot open for reading: ") + std::strerror(errno))
      .file(path.string());
  // A folder opens as a stream on Linux, and its size then reads as −1.
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error(ErrorKind::kIo, "is a folder, not a file").file(path.string());
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  if (end < 0) throw Error(ErrorKind::kIo, "cannot tell the file's size").file(path.string());
  const auto size = static_cast<std::size_t>(end);
  in.seekg(0);
  Container data(size, 0);
  if (size && !in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size)))
    throw Error(ErrorKind::kIo, "read failed").file(path.string());
  return data;
}

}  // namespace

std::string read_text_file(const fs::path& path) { return read_whole<std::string>(path); }

std::vector<std::uint8_t> read_binary_file(const fs::path& path) {
  return read_whole<std::vector<std::uint8_t>>(path);
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) throw Error(ErrorKind::kIo, "cannot create folder: " + ec.message()).file(path.string());
  }
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid()) + "." +
                       std::to_string(counter.fetch_add(1));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw Error(ErrorKind::kIo, std::string("cannot create: ") + std::strerror(errno))
      .file(tmp.string());
  auto fail = [&](const char* what) {
    const std::string reason = std::string(what) + ": " + std::strerror(errno);
    ::close(fd);
    fs::remove(tmp, ec);
    return Error(ErrorKind::kIo, reason).file(path.string());
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw fail("fsync failed");
  if (::close(fd) != 0) {
    fs::remove(tmp, ec);
    throw Error(ErrorKind::kIo, std::string("close failed: ") + std::strerror(errno)).file(path.string());
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    fs::remove(tmp, ec);
    throw Error(ErrorKind::kIo, "rename into place failed: " + reason).file(path.string());
  }
}

fs::path cache_root() {
  if (const char* env = std::getenv("FACELAB_CACHE"); env && *env) return fs::path(env);
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "facelab";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "facelab";
  return fs::temp_directory_path() / "facelab-cache";
}

}  // namespace facelab
