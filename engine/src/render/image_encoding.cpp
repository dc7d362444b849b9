#include "image_encoding.h"

#include <OpenImageIO/filesystem.h>

#include <string_view>
#include <vector>

#include "facelab/error.h"
#include "facelab/file.h"

namespace facelab {

void write_image_atomic(const std::filesystem::path& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc format,
                        const void* pixels) {
  const std::string where = path.string();
  auto out = OIIO::ImageOutput::create(where);
  if (!out) throw Error(ErrorKind::kIo, "no image writer for this file type: " + OIIO::geterror()).file(where);
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput memory(bytes);
  if (!out->supports("ioproxy") || !out->set_ioproxy(&memory))
    throw Error(ErrorKind::kIo, std::string("the ") + out->format_name() + " writer cannot encode in memory")
        .file(where);
  if (!out->open(where, spec) || !out->write_image(format, pixels) || !out->close())
    throw Error(ErrorKind::kIo, "cannot encode the image: " + out->geterror()).file(where);
  write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace facelab
