// Benchmark: hogel's output stage against encode+write floors that share no code with it,
// interleaved A B A B in one process (this shared 2-vCPU machine's speed drifts between runs).
//
//   hogel_bench_output [--hogels N] [--rounds R] [--format tiff|png|exr]
//
// A 2PP job (the duck, the seed printer, LZW TIFF) is rendered once; its files are decoded with
// libtiff into 8-bit RGB and into the canonical linear float images they encode. Then, for each
// format and compression (TIFF LZW, none, deflate; PNG; EXR ZIP, none), per round:
//   A. hogel's output stage as the render loop drives it: each float image handed to
//      HogelFileWriter in bands of kBandRows rows (BeginRows, RowSink, EndRows), each band copied
//      first into a buffer its thread reuses, as the resampler leaves it in cache (orientation,
//      sRGB or half encode, file, atomic rename, checksum, journal), 2 threads; the copy is
//      counted against hogel;
//   A'. (TIFF LZW) the same through HogelFileWriter::Consume on the whole float images, which
//      reads each image from memory (the path of sinks that need whole images);
//   B. the floor: a plain libtiff / libpng / OpenEXR loop writing the decoded images (8-bit, or
//      the same values as half floats for EXR) with the same settings (TIFF: horizontal predictor
//      when compressed, ~64 kB strips) to NAME.partial, renaming it, and hashing the file's bytes
//      with XXH3, 2 threads;
//   C. (TIFF LZW) hogel's orientation + sRGB encode alone, and a plain float -> byte loop over the
//      same images, for scale: the floors never read float images.
// hogel writes no preview pyramid here: the floors write the printer files only.
// Reports images/s of both (median and range), their ratio (goal >= 0.9), minor page faults per
// image (getrusage) of both, and per further hogel of whole runs (a forked run of 2N hogels less
// one of N); checks that hogel's re-encode wrote the pixels it decoded.
#include <png.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tiffio.h>
#include <unistd.h>
#include <xxhash.h>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bench/bench_util.h"
#include "common/parallel.h"
#include "common/progress.h"
#include "formats/encode.h"
#include "formats/hogel_writer.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "jobs/job.h"
#include "jobs/output_folder.h"
#include "jobs/runner.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

struct Decoded {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // file order, 8-bit
};

Decoded ReadTiff(const std::string& path) {
  Decoded d;
  TIFF* tif = TIFFOpen(path.c_str(), "r");
  if (!tif) throw std::runtime_error(path + ": cannot open");
  uint32_t w = 0, h = 0;
  TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &h);
  d.width = int(w);
  d.height = int(h);
  d.rgb.resize(size_t(w) * h * 3);
  for (uint32_t r = 0; r < h; ++r) {
    if (TIFFReadScanline(tif, d.rgb.data() + size_t(r) * w * 3, r) < 0)
      throw std::runtime_error(path + ": read");
  }
  TIFFClose(tif);
  return d;
}

// The floors' writers: nothing of hogel's. Each writes NAME.partial, renames it and returns the
// XXH3 of the file read back.
uint64_t RenameAndHash(const std::string& partial, const std::string& path) {
  fs::rename(partial, path);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return XXH3_64bits(bytes.data(), bytes.size());
}

uint64_t FloorTiff(const std::string& path, const Decoded& d, uint16_t compression) {
  const std::string partial = path + ".partial";
  TIFF* tif = TIFFOpen(partial.c_str(), "w");
  if (!tif) throw std::runtime_error(partial + ": cannot create");
  TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(d.width));
  TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(d.height));
  TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(3));
  TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(8));
  TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_RGB);
  TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
  TIFFSetField(tif, TIFFTAG_COMPRESSION, compression);
  if (compression != COMPRESSION_NONE) TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
  const uint32_t row_bytes = uint32_t(d.width) * 3;
  const uint32_t rows_per_strip = std::max<uint32_t>(1, (64u << 10) / row_bytes);
  TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows_per_strip);
  for (uint32_t row = 0, strip = 0; row < uint32_t(d.height); row += rows_per_strip, ++strip) {
    const uint32_t rows = std::min<uint32_t>(rows_per_strip, uint32_t(d.height) - row);
    TIFFWriteEncodedStrip(tif, strip, const_cast<uint8_t*>(d.rgb.data()) + size_t(row) * row_bytes,
                          tmsize_t(rows) * row_bytes);
  }
  TIFFClose(tif);
  return RenameAndHash(partial, path);
}

uint64_t FloorPng(const std::string& path, const Decoded& d) {
  const std::string partial = path + ".partial";
  FILE* f = std::fopen(partial.c_str(), "wb");
  if (!f) throw std::runtime_error(partial + ": cannot create");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_set_IHDR(png, info, uint32_t(d.width), uint32_t(d.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < d.height; ++y) png_write_row(png, d.rgb.data() + size_t(y) * d.width * 3);
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return RenameAndHash(partial, path);
}

uint64_t FloorExr(const std::string& path, const std::vector<Imath::half>& rgb, int w, int h,
                  bool zip) {
  const std::string partial = path + ".partial";
  {
    Imf::Header header(w, h);
    header.compression() = zip ? Imf::ZIP_COMPRESSION : Imf::NO_COMPRESSION;
    Imf::FrameBuffer fb;
    for (int c = 0; c < 3; ++c) {
      const char* name = c == 0 ? "R" : c == 1 ? "G" : "B";
      header.channels().insert(name, Imf::Channel(Imf::HALF));
      fb.insert(name, Imf::Slice(Imf::HALF, (char*)(rgb.data() + c), 6, 6 * size_t(w)));
    }
    Imf::OutputFile out(partial.c_str(), header, 0);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  return RenameAndHash(partial, path);
}

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Runs f(i) for i < n on 2 plain threads.
template <typename F>
double Timed(size_t n, F&& f) {
  const auto start = std::chrono::steady_clock::now();
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next++) < n;) f(i);
  };
  std::thread a(worker), b(worker);
  a.join();
  b.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

using bench::Median;

// The rendered duck, decoded: 8-bit for the floors, canonical linear floats for hogel.
struct Inputs {
  fs::path tmp;
  RunStats stats;
  OutputSpec base_spec;
  std::vector<Decoded> files;
  std::vector<ImageF> canonical;
  std::vector<HogelIndex> index;
  std::vector<std::vector<Imath::half>> halves;  // the EXR floor's input: the same linear values
};

struct Case {
  FileFormat format;
  Compression compression;
};

// Images per second, median and range over the rounds.
struct Rates {
  size_t n = 0;
  double Rate(const std::vector<double>& s) const { return double(n) / Median(s); }
  std::string Range(const std::vector<double>& s) const {
    char buf[64];
    std::snprintf(buf, sizeof buf, "[%.1f, %.1f]",
                  double(n) / *std::max_element(s.begin(), s.end()),
                  double(n) / *std::min_element(s.begin(), s.end()));
    return buf;
  }
};

// Faults per hogel of whole runs, each in a fresh child process: a run of twice the hogels less
// this one (a run's first hogels fault in its buffers, scene and libraries once; what each further
// hogel costs is the churn that matters). Forked before this process starts any threads.
double RenderFaultsPerHogel(const Job& job, const fs::path& tmp, int hogels) {
  RunOptions o;
  o.show_progress = o.log = false;
  auto run_faults = [&](int rows) {
    Job j = job;
    j.hogels_y = rows;
    j.output.dir = (tmp / ("faults-" + std::to_string(rows))).string();
    const pid_t child = fork();
    if (child == 0) {
      Progress p;
      RunJob(j, o, &p);
      _exit(0);
    }
    int status = 0;
    rusage u{};
    wait4(child, &status, 0, &u);
    fs::remove_all(j.output.dir);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
      throw std::runtime_error("fault-count run failed");
    return double(u.ru_minflt);
  };
  return (run_faults(2 * hogels) - run_faults(hogels)) / double(hogels * hogels);
}

Inputs Render(const Job& job, const fs::path& tmp, int hogels) {
  Inputs in;
  in.tmp = tmp;
  RunOptions o;
  o.show_progress = o.log = false;
  Progress progress;
  in.stats = RunJob(job, o, &progress);
  in.base_spec =
      OutputSpec::For(HeaderOf(job, in.stats.job_hash, {}, 0, 0), {0, 0, hogels, hogels});
  for (int r = 0; r < hogels; ++r)
    for (int c = 0; c < hogels; ++c) {
      in.files.push_back(ReadTiff(job.output.dir + "/" + HogelFilePath(in.base_spec, {c, r})));
      const Decoded& d = in.files.back();
      ImageF img(d.width, d.height, 3);  // the seed profile writes unrotated, unflipped files
      for (size_t k = 0; k < d.rgb.size(); ++k)
        img.pixels[k] = SrgbToLinear(float(d.rgb[k]) / 255.0f);
      in.canonical.push_back(std::move(img));
      in.index.push_back({c, r});
    }
  for (const ImageF& img : in.canonical)
    in.halves.emplace_back(img.pixels.begin(), img.pixels.end());
  return in;
}

// hogel's output stage, rows as they come (the render loop's path), into `a`; minor faults per
// image added to `faults`.
double TimeOurs(const Inputs& in, const OutputSpec& spec, const fs::path& a, double* faults) {
  const size_t n = in.files.size();
  const OutputDir dir = OutputDir::Open(a.string(), true);
  Journal journal(dir, kJournalName, in.stats.job_hash);
  HogelFileWriter writer(spec, dir, &journal);
  std::atomic<int> slots{0};
  const long f0 = MinorFaults();
  const double s = Timed(n, [&](size_t i) {
    thread_local const int slot = slots++;
    thread_local ImageF band;
    const ImageF& img = in.canonical[i];
    RowSink* rows = writer.BeginRows(in.index[i], slot);
    rows->Begin(img.width, img.height, 3);
    for (int y0 = 0; y0 < img.height; y0 += kBandRows) {
      band.Reshape(img.width, std::min(kBandRows, img.height - y0), 3);
      std::copy(img.Pixel(0, y0), img.Pixel(0, y0) + band.pixels.size(), band.pixels.begin());
      rows->Rows(y0, band);
    }
    writer.EndRows(in.index[i], slot, nullptr);
  });
  *faults += double(MinorFaults() - f0) / double(n);
  return s;
}

// The floor: a plain writer of the format's library, from the decoded images, into `b`.
double TimeFloor(const Inputs& in, const Case& c, const fs::path& b, double* faults) {
  const size_t n = in.files.size();
  const long f1 = MinorFaults();
  const double s = Timed(n, [&](size_t i) {
    const std::string path =
        (b / ("hogel_" + std::to_string(i) + "." + FormatExtension(c.format))).string();
    if (c.format == FileFormat::kTiff) {
      FloorTiff(path, in.files[i],
                c.compression == Compression::kLzw    ? COMPRESSION_LZW
                : c.compression == Compression::kNone ? COMPRESSION_NONE
                                                      : COMPRESSION_ADOBE_DEFLATE);
    } else if (c.format == FileFormat::kPng) {
      FloorPng(path, in.files[i]);
    } else {
      FloorExr(path, in.halves[i], in.files[i].width, in.files[i].height,
               c.compression == Compression::kZip);
    }
  });
  *faults += double(MinorFaults() - f1) / double(n);
  return s;
}

// TIFF LZW only: whole images through Consume, the encode alone, and a plain conversion loop.
struct Extras {
  std::vector<double> encode, memory, whole;
};
void TimeExtras(const Inputs& in, const OutputSpec& spec, int round, Extras* x) {
  const size_t n = in.files.size();
  const fs::path w = in.tmp / ("whole-" + std::to_string(round));
  {
    const OutputDir dir = OutputDir::Open(w.string(), true);
    Journal journal(dir, kJournalName, in.stats.job_hash);
    HogelFileWriter writer(spec, dir, &journal);
    x->whole.push_back(
        Timed(n, [&](size_t i) { writer.Consume(in.index[i], in.canonical[i], nullptr); }));
  }
  fs::remove_all(w);
  // hogel's orientation + sRGB encode alone, into an image each thread reuses.
  x->encode.push_back(Timed(n, [&](size_t i) {
    thread_local EncodedImage mine;
    EncodeInto(in.canonical[i], spec.encode, &mine);
  }));
  // Memory speed for that step: a plain linear float -> byte conversion of the same images
  // (reads the floats, writes the bytes, nothing else).
  x->memory.push_back(Timed(n, [&](size_t i) {
    thread_local std::vector<uint8_t> bytes;
    const std::vector<float>& px = in.canonical[i].pixels;
    bytes.resize(px.size());
    for (size_t k = 0; k < px.size(); ++k)
      bytes[k] = uint8_t(std::min(px[k], 1.0f) * 255.0f + 0.5f);
  }));
}

// One format and compression, interleaved with its floor over the rounds; its table line.
bool MeasureCase(const Inputs& in, const Case& c, int rounds, Extras* extras) {
  OutputSpec spec = in.base_spec;
  spec.format = c.format;
  spec.compression = c.compression;
  spec.encode.half_float = c.format == FileFormat::kExr;
  // The printer files only, as the floors write: the preview pyramid's cost is the run's
  // pyramid_thread_s (README, "What a run writes").
  spec.pyramid_factors.clear();
  const size_t n = in.files.size();
  std::vector<double> ours, floor;
  double ours_faults = 0, floor_faults = 0;
  for (int round = 0; round < rounds; ++round) {
    const fs::path a = in.tmp / ("hogel-" + std::to_string(round)),
                   b = in.tmp / ("floor-" + std::to_string(round));
    fs::create_directories(b);
    ours.push_back(TimeOurs(in, spec, a, &ours_faults));
    if (c.format == FileFormat::kTiff && c.compression == Compression::kLzw) {
      TimeExtras(in, spec, round, extras);
    }
    floor.push_back(TimeFloor(in, c, b, &floor_faults));
    if (c.format == FileFormat::kTiff) {
      // The same pixels: hogel's re-encode of the decoded images is the image decoded.
      const Decoded back = ReadTiff((a / HogelFilePath(spec, in.index[n / 2])).string());
      if (back.rgb != in.files[n / 2].rgb) {
        std::fprintf(stderr,
                     "hogel_bench_output: hogel's re-encode differs from the decoded file\n");
        return false;
      }
    }
    fs::remove_all(a);
    fs::remove_all(b);
  }
  const Rates r{n};
  char ours_text[64], floor_text[64];
  std::snprintf(ours_text, sizeof ours_text, "%.1f %s", r.Rate(ours), r.Range(ours).c_str());
  std::snprintf(floor_text, sizeof floor_text, "%.1f %s", r.Rate(floor), r.Range(floor).c_str());
  std::printf("%-6s %-8s %-24s %-24s %-6.2f %.0f, %.0f\n", NameOf(c.format).c_str(),
              NameOf(c.compression).c_str(), ours_text, floor_text, r.Rate(ours) / r.Rate(floor),
              ours_faults / rounds, floor_faults / rounds);
  std::fflush(stdout);
  return true;
}

void PrintExtras(const Extras& x, size_t n, double render_faults) {
  const Rates r{n};
  if (!x.whole.empty()) {
    std::printf(
        "whole images    %.1f images/s %s: TIFF LZW through Consume, the images read from "
        "memory (rows as they come: the first line)\n",
        r.Rate(x.whole), r.Range(x.whole).c_str());
  }
  if (!x.encode.empty()) {
    std::printf(
        "8-bit encode    %.1f images/s %s: hogel's orientation + sRGB encode alone, %.1f ms per "
        "image and thread\n",
        r.Rate(x.encode), r.Range(x.encode).c_str(), 2e3 / r.Rate(x.encode));
    std::printf(
        "plain loop      %.1f images/s %s: a plain float -> byte loop over the same images, "
        "%.1f ms, for scale (the floors start from decoded bytes and never read the floats)\n",
        r.Rate(x.memory), r.Range(x.memory).c_str(), 2e3 / r.Rate(x.memory));
  }
  std::printf(
      "page faults     whole runs (scene, trace, resample, output): %.1f per further hogel\n",
      render_faults);
}

int Main(int argc, char** argv) {
  int hogels = 8, rounds = 3;
  std::optional<FileFormat> only_format;  // --format: that format's cases only
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--hogels")
      hogels = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--rounds")
      rounds = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--format" && (only_format = FromName<FileFormat>(argv[i + 1])))
      continue;
    else {
      std::fprintf(stderr,
                   "usage: hogel_bench_output [--hogels N] [--rounds R] [--format tiff|png|exr]\n");
      return 2;
    }
  }
  if (MaxWorkerSlots() < 2) {  // the writer keeps a row stream per worker slot; the bench has 2
    std::fprintf(stderr, "hogel_bench_output: needs 2 worker slots (2 cores)\n");
    return 2;
  }
  const fs::path tmp = fs::temp_directory_path() / "hogel-bench-output";
  fs::remove_all(tmp);
  Job job = LoadJob(std::string(HOGEL_SOURCE_DIR) + "/jobs/duck.toml");
  job.hogels_x = job.hogels_y = hogels;
  job.output.dir = (tmp / "render").string();
  const double render_faults = RenderFaultsPerHogel(job, tmp, hogels);
  const Inputs in = Render(job, tmp, hogels);
  const size_t n = in.files.size();
  std::printf(
      "hogel_bench_output: %zu images of %dx%d (%.0f MB of 8-bit RGB), %d rounds, 2 threads, "
      "images/s median [range]\n",
      n, in.files[0].width, in.files[0].height, double(in.files[0].rgb.size()) * double(n) / 1e6,
      rounds);
  std::printf("%-6s %-8s %-24s %-24s %-6s %s\n", "format", "compr.", "output stage", "floor",
              "ratio", "faults/image (ours, floor)");
  const Case cases[] = {
      {FileFormat::kTiff, Compression::kLzw},     {FileFormat::kTiff, Compression::kNone},
      {FileFormat::kTiff, Compression::kDeflate}, {FileFormat::kPng, Compression::kDeflate},
      {FileFormat::kExr, Compression::kZip},      {FileFormat::kExr, Compression::kNone}};
  Extras extras;
  for (const Case& c : cases) {
    if (only_format && *only_format != c.format) continue;
    if (!MeasureCase(in, c, rounds, &extras)) return 1;
  }
  PrintExtras(extras, n, render_faults);
  fs::remove_all(tmp);
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::bench::Main("hogel_bench_output", hogel::Main, argc, argv);
}
