// ibvs_render_target: renders the four-dot wall target (a 0.3 m square of 2.5 cm-radius dots on
// the wall x = 2 m) as a 640×480 PGM from a robot pose, with the truth printed as CSV. A test
// frame for ibvs_detect_dots and the docs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <ibvs/number_text.hpp>
#include <ibvs/sim/dot_renderer.hpp>
#include <ibvs/vision/pgm.hpp>

namespace {
void usage(std::FILE* out) {
  std::fputs(
      "usage: ibvs_render_target [options] OUT.pgm\n"
      "  --pose X Y THETA   robot pose on the floor [m, m, rad] (default 0.5 0.1 -0.05)\n"
      "  --tilt RAD         camera pitch up (default 0)\n"
      "  --noise SIGMA      Gaussian noise [gray level] (default 3)\n"
      "  --blur SIGMA       Gaussian blur [pixel] (default 0.5)\n"
      "  --gradient G       illumination gain change per pixel along u (default 0.0005)\n"
      "  --distractor       add a distractor blob and a smaller speck near the target\n"
      "  --seed N           noise seed (default 1)\n"
      "  --help             this text\n"
      "Prints dot,projected_u,projected_v,centroid_u,centroid_v,semi_major,semi_minor on stdout.\n",
      out);
}
}  // namespace

int main(int argc, char** argv) {
  double x = 0.5, y = 0.1, theta = -0.05, tilt = 0, noise = 3, blur = 0.5, gradient = 0.0005;
  bool distractor = false;
  unsigned seed = 1;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto num = [&]() {
      double v = 0;
      if (i + 1 >= argc || !ibvs::parse_real(argv[i + 1], v)) {
        if (i + 1 < argc)
          std::fprintf(stderr, "ibvs_render_target: %s wants a number, got '%s'\n", a.c_str(),
                       argv[i + 1]);
        usage(stderr);
        std::exit(2);
      }
      ++i;
      return v;
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--pose") {
      x = num();
      y = num();
      theta = num();
    } else if (a == "--tilt") {
      tilt = num();
    } else if (a == "--noise") {
      noise = num();
    } else if (a == "--blur") {
      blur = num();
    } else if (a == "--gradient") {
      gradient = num();
    } else if (a == "--distractor") {
      distractor = true;
    } else if (a == "--seed") {
      seed = unsigned(num());
    } else if (!a.empty() && a[0] != '-' && out.empty()) {
      out = a;
    } else {
      usage(stderr);
      return 2;
    }
  }
  if (out.empty()) {
    usage(stderr);
    return 2;
  }
  const double h = 0.15, X = 2.0, Zc = 0.3, r = 0.025;
  const std::vector<ibvs::sim::Disc<double>> discs{
      {{X, h, Zc + h}, r}, {{X, -h, Zc + h}, r}, {{X, -h, Zc - h}, r}, {{X, h, Zc - h}, r}};
  const Eigen::Vector3d forward(std::cos(theta), std::sin(theta), 0),
      left(-std::sin(theta), std::cos(theta), 0);
  Eigen::Matrix3d R;
  R << -left, -Eigen::Vector3d::UnitZ(), forward;
  R = Eigen::AngleAxisd(tilt, left) * R;
  ibvs::sim::DotRenderOptions<double> o;
  o.background = 205;
  o.dot = 35;
  o.noise_sigma = noise;
  o.blur_sigma = blur;
  o.gradient_u = gradient;
  ibvs::sim::DotRenderer<double> renderer(o, seed);
  const ibvs::Intrinsics<double> K{600, 600, 319.5, 239.5};
  std::vector<ibvs::sim::DotTruth<double>> truth(discs.size());
  ibvs::vision::GrayImage img(640, 480);
  ibvs::sim::RenderStatus rendered =
      renderer.render(img.mutable_view(), K, {R, Eigen::Vector3d(x, y, 0.3)},
                      Eigen::Vector3d::UnitX(), discs, truth);
  if (distractor && rendered == ibvs::sim::RenderStatus::ok) {
    const std::vector<ibvs::sim::ImageBlob<double>> blobs{
        {truth[1].image_centroid + Eigen::Vector2d(0, 3.2 * truth[1].semi_major),
         0.8 * truth[1].semi_major, 40},
        {truth[3].image_centroid + Eigen::Vector2d(40, -30), 1.0, 30}};
    rendered = renderer.render(img.mutable_view(), K, {R, Eigen::Vector3d(x, y, 0.3)},
                               Eigen::Vector3d::UnitX(), discs, {}, blobs);
  }
  if (rendered != ibvs::sim::RenderStatus::ok) {
    std::fprintf(stderr, "ibvs_render_target: nothing to render from there (%s)\n",
                 ibvs::sim::to_string(rendered));
    return 1;
  }
  std::puts("dot,projected_u,projected_v,centroid_u,centroid_v,semi_major,semi_minor");
  for (std::size_t i = 0; i < truth.size(); ++i)
    std::printf("%zu,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f\n", i, truth[i].projected_centre.x(),
                truth[i].projected_centre.y(), truth[i].image_centroid.x(),
                truth[i].image_centroid.y(), truth[i].semi_major, truth[i].semi_minor);
  const auto st = ibvs::vision::write_pgm(out, img.view());
  if (st != ibvs::vision::PgmStatus::ok) {
    std::fprintf(stderr, "%s: %s\n", out.c_str(), ibvs::vision::to_string(st));
    return 1;
  }
  return 0;
}
