#include "autoseal/registration/registered_overlay.h"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/vision/overlay.h"

namespace autoseal::registration {

namespace {

const cv::Scalar kMarkerColour(255, 200, 0);    // blue-cyan: the markers as found
const cv::Scalar kFittedColour(255, 0, 255);    // magenta: where the fitted pose puts their corners

cv::Point to_int(cv::Point2d p) { return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))}; }

}  // namespace

std::vector<cv::Point3d> path_points_in_field(const RegisteredResult& result, double part_height_mm) {
  std::vector<cv::Point3d> points;
  const vision::SealpathResult& path = result.placement ? result.machine : result.field;
  points.reserve(path.lattice.size());
  for (const vision::LatticePoint& q : path.lattice) {
    cv::Point2d p = cv::Point2d(q) * path.step_mm;
    if (result.placement) p = result.placement->to_field(p);
    points.emplace_back(p.x, p.y, part_height_mm);
  }
  return points;
}

void draw_mat_markers(vision::OverlayCanvas& canvas, const CameraModel& camera, const MatSighting& sighting,
                      const PoseFit& fit) {
  const int thin = std::max(1, static_cast<int>(std::lround(canvas.unit)));
  for (size_t m = 0; m < sighting.markers.size(); ++m) {
    const MarkerSighting& marker = sighting.markers[m];
    std::vector<cv::Point> found;
    for (const cv::Point2d& c : marker.corners_px) found.push_back(to_int(canvas.from_photo(c)));
    cv::polylines(canvas.image, std::vector<std::vector<cv::Point>>{found}, true, kMarkerColour, thin, cv::LINE_AA);
    const std::array<cv::Point3d, 4> corners = marker_corners(marker.id);
    for (const cv::Point2d& f : project_to_photo(camera, fit.pose, std::vector<cv::Point3d>(corners.begin(), corners.end()))) {
      cv::drawMarker(canvas.image, to_int(canvas.from_photo(f)), kFittedColour, cv::MARKER_CROSS,
                     static_cast<int>(8 * canvas.unit), thin);
    }
    char label[64];
    std::snprintf(label, sizeof label, "id %d  %.2f px", marker.id, m < fit.marker_rms_px.size() ? fit.marker_rms_px[m] : 0.0);
    cv::putText(canvas.image, label, to_int(canvas.from_photo(marker.corners_px[3]) + cv::Point2d(0, 16 * canvas.unit)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45 * canvas.unit, kMarkerColour, thin, cv::LINE_AA);
  }
}

cv::Mat render_mat_check(const cv::Mat& photo, const CameraModel& camera, const MatSighting& sighting,
                         const PoseFit& fit, const std::string& source, int max_width) {
  vision::OverlayCanvas canvas = vision::overlay_canvas(photo, max_width);
  draw_mat_markers(canvas, camera, sighting, fit);
  // The mat's edge and the field's border on the table, sampled finely so the lens's bending shows.
  const auto rectangle = [&](double x0, double y0, double x1, double y1) {
    std::vector<cv::Point3d> edge;
    const cv::Point2d corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    for (int side = 0; side < 4; ++side) {
      const cv::Point2d a = corners[side], b = corners[(side + 1) % 4];
      for (int k = 0; k < 50; ++k) {
        const cv::Point2d p = a + (b - a) * (k / 50.0);
        edge.emplace_back(p.x, p.y, 0.0);
      }
    }
    std::vector<cv::Point2d> on_canvas;
    for (const cv::Point2d& px : project_to_photo(camera, fit.pose, edge)) on_canvas.push_back(canvas.from_photo(px));
    return on_canvas;
  };
  vision::draw_outline(canvas, rectangle(FieldMat::kMinX, FieldMat::kMaxY, FieldMat::kMaxX, FieldMat::kMinY));
  vision::draw_outline(canvas, rectangle(0, 0, FieldMat::kFieldWidth, -FieldMat::kFieldHeight));
  std::vector<std::string> lines;
  char line[200];
  lines.push_back(source);
  std::snprintf(line, sizeof line, "%d of 4 markers, fit %.2f px RMS (at most %.1f px for a job)", fit.markers_used,
                fit.rms_px, kMaxMarkerFitRmsPx);
  lines.push_back(line);
  std::snprintf(line, sizeof line, "camera at (%.1f, %.1f) field mm, %.1f mm above the table, tilted %.1f deg",
                fit.camera_mm.x, fit.camera_mm.y, fit.camera_mm.z, fit.tilt_deg);
  lines.push_back(line);
  lines.push_back("blue: markers found   magenta: fitted corners   green: the mat and the field on the table");
  vision::draw_legend(canvas, lines);
  return canvas.image;
}

cv::Mat render_registered_overlay(const cv::Mat& photo, const CameraModel& camera, const RegisteredResult& result,
                                  double part_height_mm, const std::string& source, int max_width) {
  vision::OverlayCanvas canvas = vision::overlay_canvas(photo, max_width);
  const auto projected = [&](const std::vector<cv::Point3d>& field) {
    std::vector<cv::Point2d> out;
    for (const cv::Point2d& px : project_to_photo(camera, result.fit.pose, field)) out.push_back(canvas.from_photo(px));
    return out;
  };
  draw_mat_markers(canvas, camera, result.sighting, result.fit);
  std::vector<cv::Point3d> outline;
  for (const cv::Point2d& p : result.field.outline_mm) outline.emplace_back(p.x, p.y, part_height_mm);
  vision::draw_outline(canvas, projected(outline));
  const std::vector<cv::Point2d> path = projected(path_points_in_field(result, part_height_mm));
  if (!path.empty()) vision::draw_path(canvas, path, path.front());

  const vision::SealpathResult& r = result.placement ? result.machine : result.field;
  std::vector<std::string> lines;
  char line[200];
  lines.push_back(source);
  std::snprintf(line, sizeof line, "registered on the mat: %d markers, fit %.2f px RMS; camera.yml %.2f px RMS",
                result.fit.markers_used, result.fit.rms_px, camera.avg_reprojection_error);
  lines.push_back(line);
  std::snprintf(line, sizeof line, "camera %.0f mm above the table, tilted %.1f deg; top face at %.1f mm",
                result.fit.camera_mm.z, result.fit.tilt_deg, part_height_mm);
  lines.push_back(line);
  std::snprintf(line, sizeof line, "%zu codes   length %.1f mm   step %.4g mm   %s frame", r.codes.size(), r.length_mm,
                r.step_mm, result.placement ? "machine" : "field");
  lines.push_back(line);
  if (result.placement) {
    std::snprintf(line, sizeof line, "start (%.2f, %.2f) field mm = (%.2f, %.2f) machine mm", result.start_field_mm.x,
                  result.start_field_mm.y, result.machine.start_mm.x, result.machine.start_mm.y);
  } else {
    std::snprintf(line, sizeof line, "start (%.2f, %.2f) field mm", result.start_field_mm.x, result.start_field_mm.y);
  }
  lines.push_back(line);
  lines.push_back("green: top face's edge   red: robot path   blue: markers found   magenta: fitted corners");
  vision::draw_legend(canvas, lines);
  return canvas.image;
}

}  // namespace autoseal::registration
