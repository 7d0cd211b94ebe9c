#include "autoseal/vision/pipeline.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "autoseal/vision/contour_method.h"
#include "autoseal/vision/inset.h"
#include "autoseal/vision/paper_method.h"
#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {

namespace {

[[noreturn]] void bad_option(const std::string& message) {
  throw VisionError(VisionErrorKind::kBadOption, message);
}

// Detection runs at about half a lattice step per pixel (never coarser than 640 px across the field):
// finer pixels add Canny cost without changing the lattice path; the outline is refined on the full
// photo afterwards.
constexpr double kFocusedBlurPx = 0.95;  // edge_blur_px of the synthetic photos: 0.77-0.90

int working_scale_for(double mm_per_px, const SealpathOptions& options) {
  const double target_mm_per_px = std::min(options.step_mm / 2.0, options.field.width_mm / 640.0);
  return std::max(1, static_cast<int>(std::floor(target_mm_per_px / mm_per_px + 1e-9)));
}

void detect_with_contours(const cv::Mat& grey, const cv::Mat& edge_grey, const SealpathOptions& options,
                          const FieldFrame& frame, SealpathResult& result) {
  const int scale = working_scale_for(frame.mm_per_px, options);
  // Crop to a multiple of the scale so working pixel u covers full pixels [u s, u s + s) exactly.
  const cv::Mat full = grey(cv::Rect(0, 0, grey.cols / scale * scale, grey.rows / scale * scale));
  cv::Mat working;
  if (scale > 1) {
    cv::resize(full, working, cv::Size(full.cols / scale, full.rows / scale), 0, 0, cv::INTER_AREA);
  } else {
    working = full;
  }
  const EdgeMap edges = detect_edges(working, options.canny);
  result.working_scale = scale;
  result.canny = edges.thresholds;
  PartOutline part;
  for (const int radius : {1, 2, 3, 5}) {
    PartRules rules;
    rules.grown_by = radius;
    part = choose_part(close_edge_gaps(edges.edges, radius), rules);
    result.closing_radius = radius;
    if (part.closed) {
      break;
    }
  }
  if (!part.closed) {
    std::ostringstream message;
    message << "no part found: the biggest outline stays open even after bridging gaps of "
            << result.closing_radius * scale * frame.mm_per_px
            << " mm (too dim, glare on the edge, or the part blends into the background?)";
    throw VisionError(VisionErrorKind::kNoPart, message.str());
  }
  const cv::Mat edges_full = edge_grey.empty() ? full : edge_grey(cv::Rect(0, 0, full.cols, full.rows));
  result.outline_px = refine_outline(edges_full, part.contour, scale);
  // Which turns are blurred sharp corners (restored) and which are the part's own rounds (kept)? The
  // outline passes a sharp corner by about 1.1 px at a focused lens's blur (the synthetic photos'
  // edges measure sigma 0.77-0.90 px here), more in a blurrier photo, and at least 1.1 target working
  // px (0.69 mm at the default step) where the pixels are finer than that: a round whose cut is
  // smaller (a radius under ~1.7 mm, ~3 mm at 320x240) cannot be told from a sharp corner.
  const double blur = edge_blur_px(edges_full, result.outline_px);
  const double target_mm = std::min(options.step_mm / 2.0, options.field.width_mm / 640.0);
  const double limit_px = 1.1 * std::max({1.0, blur / kFocusedBlurPx, static_cast<double>(scale), target_mm / frame.mm_per_px});
  restore_corners(result.outline_px, scale, limit_px / scale);
}

void detect_with_paper_method(const cv::Mat& grey, const SealpathOptions& options, SealpathResult& result) {
  const EdgeMap edges = detect_edges(grey, options.canny);
  result.canny = edges.thresholds;
  const ProjectionBox box = localise_by_projection(edges.edges);
  const double box_area = box.empty() ? 0.0 : double(box.x2 - box.x1 + 1) * (box.y2 - box.y1 + 1);
  if (box.empty() || box_area < 0.01 * grey.size().area()) {
    throw VisionError(VisionErrorKind::kNoPart,
                      "no part found: the integral projections of the edge image show no object");
  }
  if (box.x1 <= 1 || box.y1 <= 1 || box.x2 >= grey.cols - 2 || box.y2 >= grey.rows - 2) {
    throw VisionError(VisionErrorKind::kPartTouchesEdge,
                      "the edges reach the frame edge (projection box touches the image border); the paper "
                      "method needs the whole part inside the photo");
  }
  const std::vector<cv::Point> ring = connect_pixels(quadrant_scan(edges.edges, box));
  if (ring.size() < 4) {
    throw VisionError(VisionErrorKind::kNoPart, "no part found: the quadrant scan found no outline");
  }
  result.outline_px.assign(ring.begin(), ring.end());
}

}  // namespace

const char* to_string(Method method) { return method == Method::kPaper ? "paper" : "contour"; }

void validate_options(const SealpathOptions& options) {
  if (!std::isfinite(options.step_mm) || options.step_mm < 0.05 || options.step_mm > 50.0) {
    bad_option("--step must be between 0.05 and 50 mm");
  }
  if (!std::isfinite(options.inset_mm) || options.inset_mm < 0.0 || options.inset_mm > 500.0 ||
      options.inset_mm >= 0.5 * std::min(options.field.width_mm, options.field.height_mm)) {
    bad_option("--inset must be between 0 and 500 mm and less than half the field");
  }
  if (options.canny) {
    const CannyThresholds& c = *options.canny;
    if (!std::isfinite(c.low) || !std::isfinite(c.high) || c.low <= 0.0 || c.low > c.high || c.high > 10000.0) {
      bad_option("--canny LOW,HIGH needs 0 < LOW <= HIGH <= 10000");
    }
  }
}

SealpathResult run_sealpath(const cv::Mat& grey, const SealpathOptions& options, const cv::Mat& edge_grey) {
  CV_Assert(grey.type() == CV_8UC1);
  CV_Assert(edge_grey.empty() || (edge_grey.type() == CV_8UC1 && edge_grey.size() == grey.size() &&
                                  options.method == Method::kContour));
  validate_options(options);
  const FieldFrame frame = field_frame_for(grey.size(), options.field);
  if (options.field.width_mm / options.step_mm > 20000.0) {
    bad_option("--step is too fine for the field (more than 20000 steps across it)");
  }
  SealpathResult result;
  result.method = options.method;
  result.image_size = grey.size();
  result.mm_per_px = frame.mm_per_px;
  result.step_mm = options.step_mm;
  result.direction = options.direction;
  result.inset_mm = options.inset_mm;

  if (options.method == Method::kPaper) {
    detect_with_paper_method(grey, options, result);
  } else {
    detect_with_contours(grey, edge_grey, options, frame, result);
  }
  result.outline_mm.reserve(result.outline_px.size());
  for (const cv::Point2d& p : result.outline_px) {
    result.outline_mm.push_back(frame.to_mm(p));
  }
  plan_path(result.outline_mm, options, frame.mm_per_px, result);
  result.start_px = frame.to_px(result.start_mm);
  return result;
}

void plan_path(const std::vector<cv::Point2d>& outline_mm, const SealpathOptions& options, double resolution_mm,
               SealpathResult& result) {
  result.bead_mm = options.inset_mm > 0.0
                       ? inset_outline(outline_mm, options.inset_mm, std::min(options.step_mm, resolution_mm * 4) / 8.0)
                       : outline_mm;
  std::vector<LatticePoint> ring = resample_onto_lattice(result.bead_mm, options.step_mm);
  if (ring.size() < 4) {
    throw VisionError(VisionErrorKind::kNoPart, "no part found: the outline is smaller than a few lattice steps");
  }
  result.lattice = orient_from_leftmost(std::move(ring), options.direction);
  result.codes = codes_for_ring(result.lattice);
  result.start_mm = cv::Point2d(result.lattice.front()) * options.step_mm;
  result.length_mm = path_length_mm(result.codes, options.step_mm);
}

CodesFile codes_file_for(const SealpathResult& result, const std::string& source) {
  CodesFile file;
  file.source = source;
  file.mm_per_px = result.mm_per_px;
  file.step_mm = result.step_mm;
  auto rounded = [](double value, double unit) { return std::round(value / unit) / (1.0 / unit); };
  file.start_px = PointXY{rounded(result.start_px.x, 0.001), rounded(result.start_px.y, 0.001)};
  file.start_mm = PointXY{result.start_mm.x, result.start_mm.y};
  file.direction = result.direction;
  file.length_mm = rounded(result.length_mm, 0.001);
  file.codes = result.codes;
  return file;
}

}  // namespace autoseal::vision
