// Synthetic photos of cast parts on a dark background with exactly known outlines, for the vision
// tests, the benchmark and the bundled sample (samples/engine_block.jpg).
#ifndef AUTOSEAL_TESTS_VISION_SCENE_H
#define AUTOSEAL_TESTS_VISION_SCENE_H

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace autoseal::scene {

enum class PartKind {
  kRoundedRectangle,  // 240 x 160 mm, 20 mm corner radius
  kChamferedCover,    // 260 x 170 mm, 25 mm chamfers, a 40 x 25 mm notch in the top edge
  kLBracket,          // 240 x 180 mm L: 80 mm upright on the left, 70 mm foot at the bottom
  kPlateWithEars,     // 220 x 140 mm plate, two bolt ears (r 22 mm) on the top edge and two below
  kEngineBlock,       // an engine-block-like casting: ears on every side, a bay, a step, a boss
  // Cast-like fillets (field mode's weakest case at 320x240, 1.25 mm/px):
  kFilletedEars,      // kPlateWithEars' plate and ears, each ear blended into the plate by concave
                      // fillets of 2 to 6 mm radius, the plate's corners rounded (4 to 8 mm)
  kFilletedL,         // kLBracket's L, the inward turn filleted (3 mm), a 30 x 20 mm slot in the
                      // foot's end with 2 and 6 mm fillets, the outer corners rounded (3 to 8 mm)
};

const char* to_string(PartKind kind);

struct SceneOptions {
  cv::Size size{320, 240};
  double field_width_mm = 400.0;   // the field height follows the image aspect
  PartKind part = PartKind::kRoundedRectangle;
  cv::Point2d centre_mm{200.0, -150.0};  // field frame (X right, Y up)
  double rotation_deg = 0.0;
  bool inner_features = true;   // bores, bolt heads, ribs, grooves inside the outline
  bool stray_washer = false;    // a small washer lying on the background
  bool second_part = false;     // a copy of the part of similar size (ambiguous scene)
  bool shadow = false;          // soft shadow cast to the lower right
  bool glare = false;           // a bright specular spot over one edge
  double gradient = 0.25;       // lighting falls off by this fraction from left to right
  double part_level = 165.0;    // grey level of the part, before lighting
  double background_level = 32.0;
  double texture = 10.0;        // amplitude of the cast surface texture (grey levels)
  double noise_sigma = 2.0;     // sensor noise (grey levels)
  double light = 1.0;           // overall exposure (dim light < 1)
  int jpeg_quality = 0;         // 0: no JPEG round trip
  uint64_t seed = 1;
};

struct Scene {
  cv::Mat image;                       // CV_8UC3
  std::vector<cv::Point2d> outline_mm; // the part's true outline, field frame, closed, clockwise
  double mm_per_px = 0.0;
};

// The outline of a part kind, centred at `centre_mm`, rotated, in the field frame (mm, Y up).
std::vector<cv::Point2d> part_outline_mm(PartKind kind, cv::Point2d centre_mm, double rotation_deg);

Scene render_scene(const SceneOptions& options);

// Symmetric Hausdorff distance between two closed polylines (sampled every 0.05 mm).
double hausdorff_mm(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b);

}  // namespace autoseal::scene

#endif  // AUTOSEAL_TESTS_VISION_SCENE_H
