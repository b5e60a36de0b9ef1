#include "formats/image_files.h"

#include <png.h>
#include <tiffio.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <cerrno>
#include <csetjmp>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "common/error.h"
#include "formats/atomic_file.h"

namespace hogel {
namespace {

// What the OS said about a failed write, when it says something useful (a full disk above all).
std::string IoHint() {
  if (errno == ENOSPC) return " (no space left on device)";
  if (errno == EDQUOT) return " (disk quota exceeded)";
  if (errno == EACCES || errno == EROFS) return std::string(" (") + std::strerror(errno) + ")";
  return "";
}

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

uint16_t TiffCompression(const std::string& c) {
  if (c == "lzw") return COMPRESSION_LZW;
  if (c == "deflate") return COMPRESSION_ADOBE_DEFLATE;
  return COMPRESSION_NONE;
}

// Writes one page (directory) into an open TIFF.
bool WriteTiffPage(TIFF* tif, const EncodedImage& img, uint16_t compression, int page, int pages) {
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(img.width));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(img.height));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(img.channels));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(img.bit_depth));
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, img.channels == 1 ? PHOTOMETRIC_MINISBLACK : PHOTOMETRIC_RGB);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
  if (compression != COMPRESSION_NONE) TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  TIFFSetField(tif, TIFFTAG_ORIENTATION, ORIENTATION_TOPLEFT);
  TIFFSetField(tif, TIFFTAG_SOFTWARE, "hogel");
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

void WriteTiff(const std::string& path, const std::vector<const EncodedImage*>& pages,
               const std::string& compression) {
  InstallTiffHandlers();
  AtomicPath out(path);
  tiff_error.clear();
  errno = 0;
  TIFF* tif = TIFFOpen(out.Temp().c_str(), "w");
  if (!tif) throw RuntimeError(path + ": cannot create TIFF file: " + tiff_error + IoHint());
  bool ok = true;
  for (size_t i = 0; i < pages.size() && ok; ++i) {
    ok = WriteTiffPage(tif, *pages[i], TiffCompression(compression), int(i), int(pages.size()));
  }
  ok = ok && TIFFFlush(tif) == 1;
  TIFFClose(tif);
  if (!ok) throw RuntimeError(path + ": TIFF write failed: " + tiff_error + IoHint());
  out.Commit();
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

void WritePng(const std::string& path, const EncodedImage& img) {
  AtomicPath out(path);
  errno = 0;
  FILE* f = std::fopen(out.Temp().c_str(), "wb");
  if (!f) throw RuntimeError(path + ": cannot create PNG file: " + std::strerror(errno));
  PngErrorState state;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, PngError, PngWarning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(state.jump)) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    throw RuntimeError(path + ": PNG write failed: " + state.message + IoHint());
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, uint32_t(img.width), uint32_t(img.height), img.bit_depth,
               img.channels == 1 ? PNG_COLOR_TYPE_GRAY : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  if (img.bit_depth == 16) png_set_swap(png);  // our 16-bit samples are little-endian
  for (int y = 0; y < img.height; ++y) {
    png_write_row(png, img.bytes.data() + size_t(y) * img.RowBytes());
  }
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  bool ok = std::fflush(f) == 0 && !std::ferror(f);
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) throw RuntimeError(path + ": PNG write failed: " + std::strerror(errno));
  out.Commit();
}

void WriteExr(const std::string& path, const EncodedImage& img, const std::string& compression) {
  AtomicPath out(path);
  try {
    Imf::Header header(img.width, img.height);
    header.compression() = compression == "zip" ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
    const char* rgb[] = {"R", "G", "B"};
    const char* gray[] = {"Y"};
    const char** names = img.channels == 1 ? gray : rgb;
    Imf::FrameBuffer fb;
    const size_t px = sizeof(uint16_t) * img.channels;
    for (int c = 0; c < img.channels; ++c) {
      header.channels().insert(names[c], Imf::Channel(Imf::HALF));
      char* base = reinterpret_cast<char*>(const_cast<uint8_t*>(img.bytes.data())) + c * 2;
      fb.insert(names[c], Imf::Slice(Imf::HALF, base, px, px * img.width));
    }
    Imf::OutputFile file(out.Temp().c_str(), header, 0);  // 0: no EXR threads; we parallelise over hogels
    file.setFrameBuffer(fb);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    throw RuntimeError(path + ": EXR write failed: " + e.what() + IoHint());
  }
  out.Commit();
}

}  // namespace

std::string FormatExtension(const std::string& format) {
  if (format == "tiff") return "tif";
  return format;
}

void WriteImageFile(const std::string& path, const EncodedImage& image, const std::string& format,
                    const std::string& compression) {
  if (format == "tiff") {
    WriteTiff(path, {&image}, compression);
  } else if (format == "png") {
    WritePng(path, image);
  } else if (format == "exr") {
    WriteExr(path, image, compression);
  } else {
    throw RuntimeError(path + ": unknown file format '" + format + "'");
  }
}

void WriteMultiPageTiff(const std::string& path, const std::vector<EncodedImage>& pages,
                        const std::string& compression) {
  std::vector<const EncodedImage*> ptrs;
  for (const EncodedImage& p : pages) ptrs.push_back(&p);
  WriteTiff(path, ptrs, compression);
}

}  // namespace hogel
