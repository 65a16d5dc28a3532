// ibvs_detect_dots: runs the dot detector on a PGM frame or a directory of them, for debugging
// real camera footage. Writes, per frame, an annotated PGM (each blob's box outlined, its
// sub-pixel centre marked by a cross) and one CSV of every blob of every frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <ibvs/number_text.hpp>
#include <ibvs/vision/blob_detector.hpp>
#include <ibvs/vision/pgm.hpp>

namespace fs = std::filesystem;
using namespace ibvs::vision;

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: ibvs_detect_dots [options] INPUT\n"
      "  INPUT                 a .pgm file (P5/P2, 8-bit) or a directory of them\n"
      "  --out DIR             where annotated frames and dots.csv go (default: .)\n"
      "  --light               light dots on a dark background (default: dark on light)\n"
      "  --threshold N|otsu|local  fixed, Otsu's per frame, or per 32-px tile relative to the\n"
      "                        local background (default: local, survives uneven lighting)\n"
      "  --min-area N          smallest blob [pixel] (default 5)\n"
      "  --max-area N          largest blob [pixel] (default 40000)\n"
      "  --min-fit F           smallest ellipse fit in (0, 1] (default 0.8)\n"
      "  --max-aspect F        largest axis ratio (default 4)\n"
      "  --margin N            box growth for the sub-pixel centre (default 2; more if blurred)\n"
      "  --help                this text\n"
      "Outputs: DIR/<frame>_dots.pgm (boxes and centre crosses drawn in the inverse of the\n"
      "background) and DIR/dots.csv with columns\n"
      "  "
      "frame,blob,u,v,binary_u,binary_v,area,box_x,box_y,box_w,box_h,semi_major,semi_minor,ellipse_"
      "fit,contrast,threshold\n"
      "(u, v) is the sub-pixel centre: pixel (x, y) has its centre at (x, y). Exit status 0 when\n"
      "every frame was read, 1 if some could not be, 2 on a usage error.\n",
      out);
}

void draw_annotations(GrayImage& img, std::span<const Blob<double>> blobs, bool dark) {
  const std::uint8_t ink = dark ? 255 : 0, edge = dark ? 0 : 255;
  const auto put = [&](int x, int y, std::uint8_t v) {
    if (x >= 0 && y >= 0 && x < img.width() && y < img.height()) img.at(x, y) = v;
  };
  for (const Blob<double>& b : blobs) {
    const int x0 = b.box.x - 2, y0 = b.box.y - 2, x1 = b.box.right() + 1, y1 = b.box.bottom() + 1;
    for (int x = x0; x <= x1; ++x) put(x, y0, edge), put(x, y1, edge);
    for (int y = y0; y <= y1; ++y) put(x0, y, edge), put(x1, y, edge);
    const int cx = int(std::lround(b.centre.x())), cy = int(std::lround(b.centre.y()));
    const int arm = std::max(2, int(b.semi_minor / 2));
    for (int k = -arm; k <= arm; ++k) put(cx + k, cy, ink), put(cx, cy + k, ink);
  }
}

}  // namespace

/// The option's value as a number in [lo, hi], or a message and exit status 2.
double number(const std::string& option, const std::string& text, double lo, double hi) {
  double v = 0;
  if (!ibvs::parse_real(text, v) || v < lo || v > hi) {
    std::fprintf(stderr, "ibvs_detect_dots: %s wants a number in [%g, %g], got '%s'\n",
                 option.c_str(), lo, hi, text.c_str());
    std::exit(2);
  }
  return v;
}

int whole(const std::string& option, const std::string& text, long long lo, long long hi) {
  long long v = 0;
  if (!ibvs::parse_integer(text, lo, hi, v)) {
    std::fprintf(stderr, "ibvs_detect_dots: %s wants an integer in [%lld, %lld], got '%s'\n",
                 option.c_str(), lo, hi, text.c_str());
    std::exit(2);
  }
  return int(v);
}

int main(int argc, char** argv) {
  DetectorConfig config;  // the local threshold: made for full frames
  std::string input, out_dir = ".";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage(stderr);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--out") {
      out_dir = next();
    } else if (a == "--light") {
      config.polarity = Polarity::light_on_dark;
    } else if (a == "--threshold") {
      const std::string v = next();
      if (v == "otsu") {
        config.threshold_mode = ThresholdMode::otsu;
      } else if (v == "local") {
        config.threshold_mode = ThresholdMode::local;
      } else {
        config.threshold_mode = ThresholdMode::fixed;
        config.threshold = whole(a, v, 0, 255);
      }
    } else if (a == "--min-area") {
      config.min_area = whole(a, next(), 1, 1 << 24);
    } else if (a == "--max-area") {
      config.max_area = whole(a, next(), 1, 1 << 24);
    } else if (a == "--min-fit") {
      config.min_ellipse_fit = number(a, next(), 0, 1);
    } else if (a == "--max-aspect") {
      config.max_aspect = number(a, next(), 1, 1e6);
    } else if (a == "--margin") {
      config.refine_margin = whole(a, next(), 0, 16);
    } else if (!a.empty() && a[0] != '-' && input.empty()) {
      input = a;
    } else {
      usage(stderr);
      return 2;
    }
  }
  if (input.empty()) {
    usage(stderr);
    return 2;
  }

  std::vector<fs::path> frames;
  std::error_code ec;
  if (fs::is_directory(input, ec)) {
    for (const auto& entry : fs::directory_iterator(input, ec))
      if (entry.is_regular_file() && entry.path().extension() == ".pgm")
        frames.push_back(entry.path());
    std::sort(frames.begin(), frames.end());
  } else {
    frames.push_back(input);
  }
  fs::create_directories(out_dir, ec);
  std::ofstream csv(fs::path(out_dir) / "dots.csv");
  if (!csv) {
    std::fprintf(stderr, "cannot write %s\n", (fs::path(out_dir) / "dots.csv").c_str());
    return 1;
  }
  csv << "frame,blob,u,v,binary_u,binary_v,area,box_x,box_y,box_w,box_h,semi_major,semi_minor,"
         "ellipse_fit,contrast,"
         "threshold\n";
  int failures = 0;
  BlobDetector<double> detector(
      config, {.max_width = 8192, .max_height = 8192, .max_components = 1 << 16, .max_blobs = 256});
  GrayImage img;
  for (const fs::path& path : frames) {
    const PgmStatus ps = read_pgm(path.string(), img);
    if (ps != PgmStatus::ok) {
      std::fprintf(stderr, "%s: %s\n", path.c_str(), to_string(ps));
      ++failures;
      continue;
    }
    const DetectionStatus ds = detector.detect(img.view());
    std::printf("%s: %dx%d, %s, %zu blob(s), threshold %d (-1: local)\n", path.filename().c_str(),
                img.width(), img.height(), to_string(ds), detector.blobs().size(),
                detector.threshold());
    if (ds == DetectionStatus::no_blob)
      std::printf("  %s\n", describe(detector.counts(), config).c_str());
    int k = 0;
    for (const Blob<double>& b : detector.blobs()) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "%s,%d,%.4f,%.4f,%.4f,%.4f,%d,%d,%d,%d,%d,%.3f,%.3f,%.4f,%.1f,%d\n",
                    path.filename().c_str(), k++, b.centre.x(), b.centre.y(), b.binary_centre.x(),
                    b.binary_centre.y(), b.area, b.box.x, b.box.y, b.box.width, b.box.height,
                    b.semi_major, b.semi_minor, b.ellipse_fit, b.contrast, detector.threshold());
      csv << line;
    }
    draw_annotations(img, detector.blobs(), config.polarity == Polarity::dark_on_light);
    const fs::path annotated = fs::path(out_dir) / (path.stem().string() + "_dots.pgm");
    if (write_pgm(annotated.string(), img.view()) != PgmStatus::ok) {
      std::fprintf(stderr, "cannot write %s\n", annotated.c_str());
      ++failures;
    }
  }
  return failures ? 1 : 0;
}
