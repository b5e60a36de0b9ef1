// Hogel image files: TIFF (libtiff: 8/16-bit, none/LZW/deflate, single- or multi-page), PNG
// (libpng, 8/16-bit) and OpenEXR (half, none/ZIP). Written with the libraries directly rather than
// through OIIO: lean, fast, and byte-deterministic (no timestamps). Every write goes into a
// PendingFile (a temporary file, renamed into place by the caller); failures (a full disk, an
// unwritable folder) throw RuntimeError naming the file. Thread-safe.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "formats/encode.h"
#include "formats/output_dir.h"
#include "printers/profile.h"

namespace hogel {

// What a file says about itself (no timestamps: bytes stay deterministic). TIFF: Software and
// ImageDescription ("key=value; ..."); PNG: tEXt chunks; EXR: string attributes "hogel:key".
struct FileTags {
  std::string software;                                     // e.g. "hogel 0.2.0"
  std::vector<std::pair<std::string, std::string>> fields;  // e.g. {"job_hash", "..."}
  bool operator==(const FileTags&) const = default;
};

// Writes one image into `file` (not committed); `compression` must suit `format`
// (CompressionsFor).
// The file is built in memory (a buffer each thread keeps) and written in one piece, so its
// checksum comes from the bytes on their way out.
void WriteImage(PendingFile& file, const EncodedImage& image, FileFormat format,
                Compression compression, const FileTags& tags = {});
// A multi-page TIFF, one page per image (all the same size), in the given order; `page_tags` has
// one entry per page (or is empty).
// libtiff writes it through the file's descriptor (a row file can be large), so the file's
// checksum is taken by reading it back.
void WriteMultiPageTiff(PendingFile& file, std::span<const EncodedImage> pages,
                        Compression compression, const std::vector<FileTags>& page_tags = {});
// A PNG file's bytes, in memory (for files and for images embedded in pages).
std::string EncodePng(const EncodedImage& image, const FileTags& tags = {});
// Checks the structure of an image file's bytes before a decoder sees them: every size its header
// declares (EXR attribute sizes, PNG chunk lengths) must fit in the bytes present, so a corrupt
// header cannot make a library allocate gigabytes for a few kilobytes. Returns "" or what is
// wrong. TIFF is left to libtiff, which checks its offsets itself.
std::string ImageBytesProblem(const std::string& bytes);
// A single-page TIFF decoded from memory with libtiff, which reads the strips straight from the
// bytes (mapped, no copy), into buffers the caller reuses: 8-bit codes into *codes8 or 16-bit into
// *codes16 (native endian), row-major and interleaved. Returns false, touching nothing, when the
// file is not the kind hogel writes (strips, contiguous, 1 or 3 samples of 8 or 16 bits) or not
// `width` x `height` (nothing is allocated for a size a corrupt header claims; another reader then
// says what is wrong); throws RuntimeError with libtiff's message when it fails on the data.
struct TiffImageInfo {
  int width = 0, height = 0, channels = 0, bits = 0;
};
bool ReadTiffFromMemory(const std::string& bytes, int width, int height, TiffImageInfo* info,
                        std::vector<uint8_t>* codes8, std::vector<uint16_t>* codes16);
// The same, written atomically to a path (for tools and tests).
void WriteImageFile(const std::string& path, const EncodedImage& image, FileFormat format,
                    Compression compression, const FileTags& tags = {});
void WriteMultiPageTiff(const std::string& path, const std::vector<EncodedImage>& pages,
                        Compression compression);

}  // namespace hogel
