#include "formats/texture.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "common/error.h"
#include "formats/encode.h"

namespace hogel {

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
    in = OIIO::ImageInput::open(path);
  }
  if (!in) throw InputError(path, "cannot read texture: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0) {
    throw InputError(path, "texture has no pixels");
  }
  std::vector<float> raw(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, raw.data())) {
    throw InputError(path, "cannot decode texture: " + in->geterror());
  }
  const bool encoded = spec.format.basetype != OIIO::TypeDesc::FLOAT &&
                       spec.format.basetype != OIIO::TypeDesc::HALF;
  ImageF out(spec.width, spec.height, 3);
  for (size_t i = 0; i < size_t(spec.width) * spec.height; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = raw[i * spec.nchannels + (spec.nchannels >= 3 ? c : 0)];
      out.pixels[i * 3 + c] = encoded ? SrgbToLinear(v) : v;
    }
  }
  return out;
}

}  // namespace hogel
