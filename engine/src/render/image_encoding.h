// Images encoded in memory through OpenImageIO's I/O proxy, so that every image the render module writes
// goes to disk through write_file_atomic (a killed job never leaves a truncated EXR behind).
#pragma once

#include <OpenImageIO/imageio.h>

#include <filesystem>

namespace facelab {

// Encodes `pixels` (laid out as `spec` with `format`; TypeDesc::UNKNOWN for per-channel native formats) in
// the format of `path`'s extension and writes it atomically. Throws Error(kIo) naming the path.
void write_image_atomic(const std::filesystem::path& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc format,
                        const void* pixels);

}  // namespace facelab
