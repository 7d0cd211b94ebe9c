// make_sample: renders the bundled sample photo samples/engine_block.jpg and its true outline
// samples/engine_block_outline.csv (field mm, X right, Y up), see samples/README.md.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "scene/scene.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_sample OUT.jpg OUTLINE.csv\n");
    return 2;
  }
  autoseal::scene::SceneOptions options;
  options.size = cv::Size(1600, 1200);
  options.part = autoseal::scene::PartKind::kEngineBlock;
  options.centre_mm = cv::Point2d(203.0, -148.0);
  options.rotation_deg = 4.0;
  options.stray_washer = true;
  options.shadow = true;
  options.gradient = 0.2;
  options.noise_sigma = 2.5;
  options.seed = 2014;
  const autoseal::scene::Scene scene = autoseal::scene::render_scene(options);
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", scene.image, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80, cv::IMWRITE_JPEG_OPTIMIZE, 1});
  std::ofstream(argv[1], std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  std::ofstream csv(argv[2]);
  csv << "# true outline of samples/engine_block.jpg: field frame mm (X right, Y up), closed, clockwise\n";
  csv << "x_mm,y_mm\n";
  char line[64];
  for (const cv::Point2d& p : scene.outline_mm) {
    std::snprintf(line, sizeof line, "%.4f,%.4f\n", p.x, p.y);
    csv << line;
  }
  std::printf("make_sample: %s (%zu bytes), %s (%zu points)\n", argv[1], jpeg.size(), argv[2], scene.outline_mm.size());
  return 0;
}
