#include "formats/texture.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "common/error.h"
#include "common/file_io.h"
#include "formats/encode.h"

namespace hogel {
namespace {

constexpr int64_t kMaxTextureFileBytes = int64_t(2) << 30;
constexpr int64_t kMaxTextureSamples = int64_t(1) << 30;  // 16k x 16k x 4

}  // namespace

ImageF DecodeTexture(const std::string& path, const void* bytes, size_t size) {
  std::unique_ptr<OIIO::ImageInput> in;
  OIIO::Filesystem::IOMemReader memory(bytes, size);
  if (bytes) {
    // OIIO needs a file name with the right extension to pick a reader; sniff the magic bytes.
    const auto* b = static_cast<const unsigned char*>(bytes);
    std::string ext = (size > 3 && b[0] == 0x89 && b[1] == 'P') ? "png" : "jpg";
    OIIO::ImageSpec config;
    OIIO::Filesystem::IOProxy* proxy = &memory;
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
    in = OIIO::ImageInput::open("texture." + ext, &config);
  } else {
    // A FIFO or a device would be read forever: only regular files of sane size.
    CheckInputFile(path, kMaxTextureFileBytes, "texture");
    in = OIIO::ImageInput::open(path);
  }
  if (!in) throw InputError(path, "cannot read texture: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw InputError(path, "texture has no pixels");
  }
  if (int64_t(spec.width) * spec.height * spec.nchannels > kMaxTextureSamples) {
    throw InputError(path, "texture is " + std::to_string(spec.width) + "x" +
                               std::to_string(spec.height) + " with " +
                               std::to_string(spec.nchannels) + " channels; at most " +
                               std::to_string(kMaxTextureSamples >> 20) + " Mi samples are read");
  }
  std::vector<float> raw(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, raw.data())) {
    throw InputError(path, "cannot decode texture: " + in->geterror());
  }
  const bool encoded =
      spec.format.basetype != OIIO::TypeDesc::FLOAT && spec.format.basetype != OIIO::TypeDesc::HALF;
  ImageF out(spec.width, spec.height, 3);
  for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = raw[i * spec.nchannels + (spec.nchannels >= 3 ? c : 0)];
      out.pixels[i * 3 + c] = encoded ? SrgbToLinear(v) : v;
    }
  }
  return out;
}

std::string TextureFormats() {
  // OIIO: "tiff:tif,tiff;jpeg:jpg,jpe,jpeg;..."
  std::string list = OIIO::get_string_attribute("extension_list");
  std::string out;
  size_t start = 0;
  while (start < list.size()) {
    size_t end = list.find(';', start);
    if (end == std::string::npos) end = list.size();
    const std::string entry = list.substr(start, end - start);
    const size_t colon = entry.find(':');
    if (colon != std::string::npos) {
      std::string exts = entry.substr(colon + 1);
      for (char& c : exts) c = c == ',' ? ' ' : c;
      out += (out.empty() ? "" : ", ") + entry.substr(0, colon) + " (" + exts + ")";
    }
    start = end + 1;
  }
  return out;
}

}  // namespace hogel
