#include "formats/image_files.h"

#include <png.h>
#include <tiffio.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "common/byte_buffer.h"
#include "common/error.h"
#include "common/file_io.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

// libtiff reports errors through a global handler; keep the last message per thread.
thread_local std::string tiff_error;

void TiffErrorHandler(const char* module, const char* fmt, va_list args) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, args);
  tiff_error = std::string(module ? module : "libtiff") + ": " + buf;
}

void InstallTiffHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    TIFFSetErrorHandler(TiffErrorHandler);
    TIFFSetWarningHandler(nullptr);
  });
}

uint16_t TiffCompression(Compression c) {
  switch (c) {
    case Compression::kLzw:
      return COMPRESSION_LZW;
    case Compression::kDeflate:
    case Compression::kZip:
      return COMPRESSION_ADOBE_DEFLATE;
    case Compression::kNone:
      return COMPRESSION_NONE;
  }
  return COMPRESSION_NONE;
}

// Writes one page (directory) into an open TIFF.
std::string Description(const FileTags& tags) {
  std::string out;
  for (const auto& [k, v] : tags.fields) out += (out.empty() ? "" : "; ") + k + "=" + v;
  return out;
}

bool WriteTiffPage(TIFF* tif, const EncodedImage& img, uint16_t compression, int page, int pages,
                   const FileTags& tags) {
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(img.width));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(img.height));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(img.channels));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(img.bit_depth));
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC,
               img.channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
  if (compression != COMPRESSION_NONE) TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT);
  TIFFSetField(tif, TIFFTAG_SOFTWARE, tags.software.empty() ? "hogel" : tags.software.c_str());
  if (!tags.fields.empty()) TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, Description(tags).c_str());
  if (pages > 1) {
    TIFFSetField(tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
    TIFFSetField(tif, TIFFTAG_PAGENUMBER, uint16_t(page), uint16_t(pages));
  }
  // Strips of ~64 kB keep LZW/deflate effective and memory small.
  uint32_t rows_per_strip = std::max<uint32_t>(1, uint32_t((64 << 10) / img.RowBytes()));
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows_per_strip);
  for (uint32_t row = 0, strip = 0; row < uint32_t(img.height); row += rows_per_strip, ++strip) {
    uint32_t rows = std::min<uint32_t>(rows_per_strip, uint32_t(img.height) - row);
    auto* data = const_cast<uint8_t*>(img.bytes.data() + row * img.RowBytes());
    if (TIFFWriteEncodedStrip(tif, strip, data, tmsize_t(rows * img.RowBytes())) < 0) return false;
  }
  return TIFFWriteDirectory(tif) == 1;
}

// Where libtiff writes: a reused memory buffer (single-page files, then written out in one piece
// and checksummed on the way) or the pending file's descriptor (multi-page row files, which can be
// larger than is worth holding twice in memory).
struct TiffTarget {
  ByteBuffer* buffer = nullptr;
  size_t pos = 0;
};

tmsize_t TiffMemRead(thandle_t h, void* data, tmsize_t n) {
  auto* t = static_cast<TiffTarget*>(h);
  const size_t got = t->buffer->ReadAt(t->pos, data, size_t(n));
  t->pos += got;
  return tmsize_t(got);
}

tmsize_t TiffMemWrite(thandle_t h, void* data, tmsize_t n) {
  auto* t = static_cast<TiffTarget*>(h);
  t->buffer->WriteAt(t->pos, data, size_t(n));
  t->pos += size_t(n);
  return n;
}

// lseek's rule on a position in `size` bytes of memory (seeking past the end is allowed).
toff_t SeekInMemory(size_t* pos, size_t size, toff_t off, int whence) {
  const int64_t base = whence == SEEK_CUR ? int64_t(*pos) : whence == SEEK_END ? int64_t(size) : 0;
  const int64_t to = base + int64_t(off);
  if (to < 0) return toff_t(-1);
  *pos = size_t(to);
  return toff_t(to);
}

toff_t TiffMemSeek(thandle_t h, toff_t off, int whence) {
  auto* t = static_cast<TiffTarget*>(h);
  return SeekInMemory(&t->pos, t->buffer->Size(), off, whence);
}

int TiffMemClose(thandle_t) {
  return 0;
}
toff_t TiffMemSize(thandle_t h) {
  return toff_t(static_cast<TiffTarget*>(h)->buffer->Size());
}
int TiffMemMap(thandle_t, void**, toff_t*) {
  return 0;
}
void TiffMemUnmap(thandle_t, void*, toff_t) {}

// Reading from memory: the file's bytes, mapped for libtiff.
struct TiffSource {
  const std::string* bytes;
  size_t pos = 0;
};

tmsize_t TiffSourceRead(thandle_t h, void* data, tmsize_t n) {
  auto* s = static_cast<TiffSource*>(h);
  const size_t got =
      s->pos >= s->bytes->size() ? 0 : std::min(size_t(n), s->bytes->size() - s->pos);
  std::memcpy(data, s->bytes->data() + s->pos, got);
  s->pos += got;
  return tmsize_t(got);
}

tmsize_t TiffSourceWrite(thandle_t, void*, tmsize_t) {
  return -1;
}

toff_t TiffSourceSeek(thandle_t h, toff_t off, int whence) {
  auto* s = static_cast<TiffSource*>(h);
  return SeekInMemory(&s->pos, s->bytes->size(), off, whence);
}

toff_t TiffSourceSize(thandle_t h) {
  return toff_t(static_cast<TiffSource*>(h)->bytes->size());
}

int TiffSourceMap(thandle_t h, void** base, toff_t* size) {
  auto* s = static_cast<TiffSource*>(h);
  *base = const_cast<char*>(s->bytes->data());
  *size = toff_t(s->bytes->size());
  return 1;
}

// Writes the pages into `memory` when it is given, else into the file's descriptor.
void WriteTiff(PendingFile& file, ByteBuffer* memory, const std::vector<const EncodedImage*>& pages,
               Compression compression, const std::vector<FileTags>& tags) {
  InstallTiffHandlers();
  tiff_error.clear();
  TiffTarget target{memory, 0};
  int fd = -1;
  errno = 0;
  TIFF* tif = nullptr;
  if (memory) {
    memory->Clear();
    tif = TIFFClientOpen(file.Path().c_str(), "w", &target, TiffMemRead, TiffMemWrite, TiffMemSeek,
                         TiffMemClose, TiffMemSize, TiffMemMap, TiffMemUnmap);
  } else {
    // libtiff closes the descriptor it is given: give it a duplicate.
    fd = ::dup(file.RawFd());
    tif = fd >= 0 ? TIFFFdOpen(fd, file.Path().c_str(), "w") : nullptr;
  }
  if (!tif) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    throw RuntimeError(file.Path() + ": cannot create TIFF file: " + tiff_error + IoHint(e));
  }
  errno = 0;
  bool ok = true;
  static const FileTags kNone;
  for (size_t i = 0; i < pages.size() && ok; ++i) {
    ok = WriteTiffPage(tif, *pages[i], TiffCompression(compression), int(i), int(pages.size()),
                       i < tags.size() ? tags[i] : kNone);
  }
  ok = ok && TIFFFlush(tif) == 1;
  const int e = errno;
  TIFFClose(tif);
  if (!ok) throw RuntimeError(file.Path() + ": TIFF write failed: " + tiff_error + IoHint(e));
  if (memory) file.Write(memory->Data(), memory->Size());
}

struct PngErrorState {
  std::jmp_buf jump;
  char message[256] = {};
};

void PngError(png_structp png, png_const_charp msg) {
  auto* state = static_cast<PngErrorState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", msg);
  std::longjmp(state->jump, 1);
}

void PngWarning(png_structp, png_const_charp) {}

void PngAppend(png_structp png, png_bytep data, png_size_t n) {
  static_cast<ByteBuffer*>(png_get_io_ptr(png))->Append(data, n);
}

void PngFlush(png_structp) {}

}  // namespace

namespace {

// The libpng calls in a frame of their own that holds no C++ objects, so that the longjmp from
// libpng's error handler back to the setjmp here cannot clobber any (GCC's -Wclobbered).
bool WritePngStream(png_structp png, png_infop info, const EncodedImage& img, png_text* chunks,
                    int chunk_count, ByteBuffer* out, PngErrorState* state) {
  if (setjmp(state->jump)) return false;
  png_set_write_fn(png, out, PngAppend, PngFlush);
  png_set_IHDR(png, info, uint32_t(img.width), uint32_t(img.height), img.bit_depth,
               img.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  if (chunk_count > 0) png_set_text(png, info, chunks, chunk_count);
  png_write_info(png, info);
  if (img.bit_depth == 16) png_set_swap(png);  // our 16-bit samples are little-endian
  for (int y = 0; y < img.height; ++y) {
    png_write_row(png, img.bytes.data() + size_t(y) * img.RowBytes());
  }
  png_write_end(png, info);
  return true;
}

// Encodes into `out` (cleared first).
void EncodePngInto(const EncodedImage& img, const FileTags& tags, ByteBuffer* out) {
  out->Clear();
  PngErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, PngError, PngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  // Kept alive until png_write_info has copied them.
  std::vector<std::pair<std::string, std::string>> text;
  if (!tags.software.empty()) text.emplace_back("Software", tags.software);
  for (const auto& kv : tags.fields) text.push_back(kv);
  std::vector<png_text> chunks(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    chunks[i] = png_text{};
    chunks[i].compression = PNG_TEXT_COMPRESSION_NONE;
    chunks[i].key = text[i].first.data();
    chunks[i].text = text[i].second.data();
    chunks[i].text_length = text[i].second.size();
  }
  const bool ok =
      png && info && WritePngStream(png, info, img, chunks.data(), int(chunks.size()), out, &state);
  png_destroy_write_struct(&png, &info);
  if (!ok) throw RuntimeError(std::string("PNG encoding failed: ") + state.message);
}

}  // namespace

std::string EncodePng(const EncodedImage& img, const FileTags& tags) {
  ByteBuffer bytes;
  EncodePngInto(img, tags, &bytes);
  return std::string(reinterpret_cast<const char*>(bytes.Data()), bytes.Size());
}

namespace {

// OpenEXR writes through a stream: this one writes into a memory buffer (OpenEXR seeks back to
// fill in its offset table).
class MemoryStream : public Imf::OStream {
 public:
  MemoryStream(ByteBuffer* out, const std::string& path) : Imf::OStream(path.c_str()), out_(out) {
    out_->Clear();
  }
  void write(const char c[], int n) override {
    out_->WriteAt(pos_, c, size_t(n));
    pos_ += uint64_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }

 private:
  ByteBuffer* out_;
  uint64_t pos_ = 0;
};

void WriteExr(PendingFile& file, ByteBuffer* memory, const EncodedImage& img,
              Compression compression, const FileTags& tags) {
  try {
    Imf::Header header(img.width, img.height);
    header.compression() =
        compression == Compression::kZip ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
    if (!tags.software.empty()) header.insert("software", Imf::StringAttribute(tags.software));
    for (const auto& [k, v] : tags.fields) header.insert("hogel:" + k, Imf::StringAttribute(v));
    const char* rgb[] = {"R", "G", "B"};
    const char* gray[] = {"Y"};
    const char* depth[] = {"Z"};
    const bool float32 = img.bit_depth == 32;  // a depth image
    const char** names = float32 ? depth : img.channels == 1 ? gray : rgb;
    const Imf::PixelType type = float32 ? Imf::FLOAT : Imf::HALF;
    const size_t value_bytes = float32 ? 4 : 2;
    Imf::FrameBuffer fb;
    const size_t px = value_bytes * img.channels;
    for (int c = 0; c < img.channels; ++c) {
      header.channels().insert(names[c], Imf::Channel(type));
      char* base =
          reinterpret_cast<char*>(const_cast<uint8_t*>(img.bytes.data())) + c * value_bytes;
      fb.insert(names[c], Imf::Slice(type, base, px, px * img.width));
    }
    MemoryStream stream(memory, file.Path());
    {
      Imf::OutputFile out(stream, header, 0);  // 0: no EXR threads; we parallelise over hogels
      out.setFrameBuffer(fb);
      out.writePixels(img.height);
    }  // the offset table is written when the file object goes
  } catch (const RuntimeError&) {
    throw;
  } catch (const std::exception& e) {
    throw RuntimeError(file.Path() + ": EXR write failed: " + e.what());
  }
  file.Write(memory->Data(), memory->Size());
}

// Each thread builds its single-image files in one buffer that it keeps (at most the largest
// file it wrote).
ByteBuffer& ThreadBuffer() {
  thread_local ByteBuffer buffer;
  return buffer;
}

}  // namespace

std::string ImageBytesProblem(const std::string& b) {
  auto u32le = [&](size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
  };
  if (b.size() >= 8 && u32le(0) == 20000630u) {  // OpenEXR: magic, version, then attributes
    // Walked as OpenEXR 3.1 reads them: a typed attribute of a fixed-size type is read at its
    // type's size whatever size it declares, a channel list up to its empty name, a preview
    // image by its width and height, anything else by its declared size.
    static const std::pair<const char*, size_t> kFixed[] = {{"box2i", 16},
                                                            {"box2f", 16},
                                                            {"compression", 1},
                                                            {"lineOrder", 1},
                                                            {"envmap", 1},
                                                            {"deepImageState", 1},
                                                            {"float", 4},
                                                            {"int", 4},
                                                            {"double", 8},
                                                            {"v2i", 8},
                                                            {"v2f", 8},
                                                            {"v2d", 16},
                                                            {"v3i", 12},
                                                            {"v3f", 12},
                                                            {"v3d", 24},
                                                            {"m33f", 36},
                                                            {"m33d", 72},
                                                            {"m44f", 64},
                                                            {"m44d", 128},
                                                            {"rational", 8},
                                                            {"timecode", 8},
                                                            {"keycode", 28},
                                                            {"chromaticities", 32},
                                                            {"tiledesc", 9}};
    size_t at = 8;
    for (int attributes = 0;; ++attributes) {
      if (at >= b.size()) return "EXR header ends without its terminating byte";
      if (b[at] == '\0') return "";
      std::string type;
      for (int text = 0; text < 2; ++text) {  // name, then type, each NUL-terminated
        const size_t end = b.find('\0', at);
        if (end == std::string::npos || end - at > 255)
          return "EXR attribute name or type is corrupt";
        if (text == 1) type = b.substr(at, end - at);
        at = end + 1;
      }
      if (at + 4 > b.size()) return "EXR header is truncated";
      const uint32_t size = u32le(at);
      at += 4;
      const size_t left = b.size() - at;
      size_t used = size;
      for (const auto& [name, bytes] : kFixed) {
        if (type == name) used = bytes;
      }
      if (type == "chlist") {  // channels: name, then 16 bytes, until an empty name
        size_t p = at;
        while (p < b.size() && b[p] != '\0') {
          const size_t end = b.find('\0', p);
          if (end == std::string::npos || end - p > 255) return "EXR channel list is corrupt";
          p = end + 1 + 16;
        }
        used = p + 1 - at;
      } else if (type == "preview") {
        if (left < 8) return "EXR preview attribute is truncated";
        used = 8 + 4 * uint64_t(u32le(at)) * u32le(at + 4);
      } else if (type == "box2i" && left >= 16) {  // the data window decides OpenEXR's tables
        int32_t box[4];
        std::memcpy(box, b.data() + at, 16);
        const int64_t w = int64_t(box[2]) - box[0] + 1, h = int64_t(box[3]) - box[1] + 1;
        if (w < 1 || h < 1 || w > 16384 || h > 16384) {
          return "EXR window of " + std::to_string(w) + " x " + std::to_string(h) + " pixels";
        }
      }
      if (used > left) {
        return "EXR attribute " + std::to_string(attributes) + " (" + type.substr(0, 40) +
               ") needs " + std::to_string(used) + " bytes; the file has " + std::to_string(left) +
               " left";
      }
      at += used;
    }
  }
  static const char kPng[] = "\x89PNG\r\n\x1a\n";
  if (b.size() >= 8 && b.compare(0, 8, kPng, 8) == 0) {
    size_t at = 8;
    while (at + 12 <= b.size()) {
      const uint32_t length = __builtin_bswap32(u32le(at));
      if (length > b.size() - at - 12) {
        return "PNG chunk declares " + std::to_string(length) + " bytes; the file has " +
               std::to_string(b.size() - at - 12) + " left";
      }
      if (b.compare(at + 4, 4, "IEND") == 0) return "";
      at += 12 + size_t(length);
    }
    return "PNG file ends before its IEND chunk (truncated)";
  }
  return "";
}

bool ReadTiffFromMemory(const std::string& bytes, int width, int height, TiffImageInfo* info,
                        std::vector<uint8_t>* codes8, std::vector<uint16_t>* codes16) {
  InstallTiffHandlers();
  tiff_error.clear();
  TiffSource source{&bytes, 0};
  TIFF* tif =
      TIFFClientOpen("hogel file", "r", &source, TiffSourceRead, TiffSourceWrite, TiffSourceSeek,
                     TiffMemClose, TiffSourceSize, TiffSourceMap, TiffMemUnmap);
  if (!tif) throw RuntimeError("TIFF: cannot open: " + tiff_error);
  struct Closer {
    TIFF* t;
    ~Closer() { TIFFClose(t); }
  } closer{tif};
  uint32_t w = 0, h = 0;
  uint16_t spp = 0, bits = 0, planar = PLANARCONFIG_CONTIG, photometric = 0;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
  TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &planar);
  const bool photometric_known = TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric) == 1;
  const uint16_t expected = spp == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB;
  if (TIFFIsTiled(tif) || planar != PLANARCONFIG_CONTIG || (spp != 1 && spp != 3) ||
      !photometric_known || photometric != expected || (bits != 8 && bits != 16) ||
      int64_t(w) != width || int64_t(h) != height) {
    return false;
  }
  const size_t row_bytes = size_t(w) * spp * (bits / 8), total = row_bytes * h;
  uint8_t* out;
  if (bits == 8) {
    codes8->resize(total);
    out = codes8->data();
  } else {
    codes16->resize(total / 2);
    out = reinterpret_cast<uint8_t*>(codes16->data());
  }
  uint32_t rows_per_strip = h;
  TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &rows_per_strip);
  rows_per_strip = std::clamp<uint32_t>(rows_per_strip, 1, h);
  for (uint32_t row = 0, strip = 0; row < h; row += rows_per_strip, ++strip) {
    const size_t want = std::min<size_t>(rows_per_strip, h - row) * row_bytes;
    if (TIFFReadEncodedStrip(tif, strip, out + row * row_bytes, tmsize_t(want)) != tmsize_t(want)) {
      throw RuntimeError("TIFF: cannot decode strip " + std::to_string(strip) + ": " +
                         (tiff_error.empty() ? "truncated or corrupt" : tiff_error));
    }
  }
  *info = {int(w), int(h), int(spp), int(bits)};
  return true;
}

void WriteImage(PendingFile& file, const EncodedImage& image, FileFormat format,
                Compression compression, const FileTags& tags) {
  ByteBuffer& memory = ThreadBuffer();
  switch (format) {
    case FileFormat::kTiff:
      WriteTiff(file, &memory, {&image}, compression, {tags});
      return;
    case FileFormat::kPng:
      EncodePngInto(image, tags, &memory);
      file.Write(memory.Data(), memory.Size());
      return;
    case FileFormat::kExr:
      WriteExr(file, &memory, image, compression, tags);
      return;
  }
}

void WriteMultiPageTiff(PendingFile& file, std::span<const EncodedImage> pages,
                        Compression compression, const std::vector<FileTags>& page_tags) {
  std::vector<const EncodedImage*> ptrs;
  for (const EncodedImage& p : pages) ptrs.push_back(&p);
  WriteTiff(file, nullptr, ptrs, compression, page_tags);
}

void WriteImageFile(const std::string& path, const EncodedImage& image, FileFormat format,
                    Compression compression, const FileTags& tags) {
  PendingFile file = OutputDir::CreateAtPath(path);
  WriteImage(file, image, format, compression, tags);
  file.Commit();
}

void WriteMultiPageTiff(const std::string& path, const std::vector<EncodedImage>& pages,
                        Compression compression) {
  PendingFile file = OutputDir::CreateAtPath(path);
  WriteMultiPageTiff(file, pages, compression);
  file.Commit();
}

}  // namespace hogel
