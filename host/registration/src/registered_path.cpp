#include "autoseal/registration/registered_path.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/vision/vision_error.h"

namespace autoseal::registration {

namespace {

using vision::VisionError;
using vision::VisionErrorKind;

// The top-face view is never finer than this (mm per px): the outline finder refines edges to a
// fraction of a pixel, and a finer view of a 12 MP photo would cost more than the rest of sealpath.
constexpr double kFinestViewMmPerPx = 0.2;
constexpr double kCoarsestViewMmPerPx = 2.0;
// The mat's printed marks (the field's border line, the markers' white squares, their bits) are
// removed by an opening this wide; the top face is far wider.
constexpr double kOpeningMm = 6.0;
// What counts as the top face's lightness: this fraction of the way from the mat's dark level up to
// the face's median. The side walls, shaded, stay below it.
constexpr double kFaceThresholdFraction = 0.7;
// What is left of a printed line where it touches the face (a stub as long as the search band
// below is wide) is removed by an opening this wide; it rounds the face's convex corners by half
// of it, 0.3 mm at their tips.
constexpr double kStubOpeningMm = 1.5;
// A light region off the top face that reaches farther than this from it is a printed mark, not a
// bit of the face that the opening took off (the face's corners lose 0.3 mm).
constexpr double kEdgeBandMm = 1.5;
// A printed line (1 mm wide, blurred) fits inside a disc this wide; the top face does not. It is
// a line where it stands out of what the disc leaves by this fraction of the face's contrast.
constexpr double kPrintedLineMm = 4.0;
constexpr double kPrintedLineContrast = 0.15;
// The scale at which the face is first found (the wide opening, the levels); its edge is then
// taken at the view's own scale within 2 mm of what was found.
constexpr double kCoarseMmPerPx = 0.5;

cv::Mat disc(double diameter_px) {
  const int d = std::max(3, static_cast<int>(std::lround(diameter_px)) | 1);
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d));
}

double median_of(const cv::Mat& grey, const cv::Mat& mask) {
  int hist[256] = {};
  int count = 0;
  for (int y = 0; y < grey.rows; ++y) {
    const uint8_t* g = grey.ptr<uint8_t>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < grey.cols; ++x) {
      if (m[x]) {
        ++hist[g[x]];
        ++count;
      }
    }
  }
  int seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += hist[v];
    if (2 * seen >= count) return v;
  }
  return 0;
}

// The largest 8-connected region of a binary mask (0 or 255), holes filled; empty if none.
cv::Mat largest_region(const cv::Mat& binary) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(binary.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat region = cv::Mat::zeros(binary.size(), CV_8UC1);
  double best = 0.0;
  int best_index = -1;
  for (size_t i = 0; i < contours.size(); ++i) {
    const double area = cv::contourArea(contours[i]);
    if (area > best) {
      best = area;
      best_index = static_cast<int>(i);
    }
  }
  if (best_index >= 0) cv::drawContours(region, contours, best_index, cv::Scalar(255), cv::FILLED);
  return region;
}

// The pixels of `mask`'s 8-connected pieces that reach outside `band`, and a pixel around them
// (their blurred rims).
cv::Mat reaching_past(const cv::Mat& mask, const cv::Mat& band) {
  cv::Mat labels;
  const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
  std::vector<char> reaches(static_cast<size_t>(count), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uint8_t* b = band.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] > 0 && !b[x]) reaches[static_cast<size_t>(l[x])] = 1;
    }
  }
  cv::Mat out(mask.size(), CV_8UC1);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) o[x] = reaches[static_cast<size_t>(l[x])] ? 255 : 0;
  }
  cv::dilate(out, out, cv::Mat());
  return out;
}

}  // namespace

TopFace isolate_top_face(const cv::Mat& view_grey, double mm_per_px) {
  CV_Assert(view_grey.type() == CV_8UC1 && mm_per_px > 0.0);
  // The face is found on a coarser copy of the view (the opening that removes the mat's marks is
  // wide and at the view's own scale cost more than the rest of sealpath, 12 MP: 0.2 mm/px); only
  // the last step, at the face's edge, is at the view's scale.
  cv::Mat coarse = view_grey;
  if (2 * mm_per_px <= kCoarseMmPerPx) {  // a finer view than half the coarse scale: worth it
    const cv::Size size(std::max(1, static_cast<int>(std::lround(view_grey.cols * mm_per_px / kCoarseMmPerPx))),
                        std::max(1, static_cast<int>(std::lround(view_grey.rows * mm_per_px / kCoarseMmPerPx))));
    cv::resize(view_grey, coarse, size, 0, 0, cv::INTER_AREA);
  }
  const double coarse_mm = mm_per_px * view_grey.cols / coarse.cols;
  const cv::Mat seen = coarse > 0;  // pixels whose ray is inside the photo
  cv::Mat light;
  cv::threshold(coarse, light, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  cv::morphologyEx(light, light, cv::MORPH_OPEN, disc(kOpeningMm / coarse_mm));
  // The view of a tall part's plane reaches past the mat, onto the table around it (as light as a
  // face, and larger): light that touches the view's edge is left out (a part at the field's edge
  // is refused anyway) if what remains is larger than anything printed on the mat (twice a marker's
  // white square). Otherwise the part's face itself meets the table there (the table seen beside
  // it) and stays, as before.
  cv::Mat inside = light.clone();
  for (int x = 0; x < inside.cols; ++x) {
    for (const int y : {0, inside.rows - 1}) {
      if (inside.at<uint8_t>(y, x)) cv::floodFill(inside, cv::Point(x, y), cv::Scalar(0));
    }
  }
  for (int y = 0; y < inside.rows; ++y) {
    for (const int x : {0, inside.cols - 1}) {
      if (inside.at<uint8_t>(y, x)) cv::floodFill(inside, cv::Point(x, y), cv::Scalar(0));
    }
  }
  cv::Mat face = largest_region(inside);
  if (cv::countNonZero(face) * coarse_mm * coarse_mm < 2 * FieldMat::kMarkerMargin * FieldMat::kMarkerMargin) {
    face = largest_region(light);
  }
  if (cv::countNonZero(face) == 0) {
    throw VisionError(VisionErrorKind::kNoPart, "no part found: nothing on the mat is lighter than the mat");
  }
  cv::Mat inner, around;
  cv::erode(face, inner, disc(3.0 / coarse_mm));
  cv::dilate(face, around, disc(8.0 / coarse_mm));
  const double face_level = median_of(coarse, cv::countNonZero(inner) > 0 ? inner : face);
  const double mat_level = median_of(coarse, seen & ~around);
  const double threshold = mat_level + kFaceThresholdFraction * (face_level - mat_level);
  // Only what is as light as the face, near the face found: the walls and the mat's marks drop out.
  const cv::Mat light_in_view = view_grey >= threshold;
  // 2 mm across, and a coarse pixel more on each side when the face was found coarse (its edge is
  // there only to half a coarse pixel, and the opening rounded its corners).
  cv::dilate(face, around, disc((2.0 + (coarse_mm > mm_per_px ? 2 * coarse_mm : 0.0)) / coarse_mm));
  if (around.size() != view_grey.size()) cv::resize(around, around, view_grey.size(), 0, 0, cv::INTER_NEAREST);
  const cv::Mat as_light = light_in_view & around;
  cv::Mat opened;
  cv::morphologyEx(as_light, opened, cv::MORPH_OPEN, disc(kStubOpeningMm / mm_per_px));
  TopFace result;
  const cv::Mat top = largest_region(opened);
  result.face = cv::Mat(view_grey.size(), CV_8UC1, cv::Scalar(static_cast<int>(std::lround(mat_level))));
  view_grey.copyTo(result.face, top);
  // The face's edge as the view shows it: the threshold sits inside the edge's midway level, and the
  // face cut out there has its outline moved inward by half the blur (0.3 mm with the webcam). Off
  // the face, near it, what is a printed mark goes: what is as light as the face (a marker's white
  // square, a line) takes the mat's level, a dimmer line the level beside it (a grey opening); a
  // mark is what reaches farther than kEdgeBandMm from the face, unlike what the openings take off
  // the face's corners, which stays.
  cv::Mat band;
  cv::dilate(top, band, disc(2.0 * kEdgeBandMm / mm_per_px + 1.0));
  const cv::Rect near = cv::boundingRect(band);
  result.edges = view_grey.clone();
  if (near.empty()) return result;
  cv::Mat edges = result.edges(near);  // a window onto result.edges
  const cv::Mat off_face = ~top(near);
  edges.setTo(cv::Scalar(static_cast<int>(std::lround(mat_level))),
              reaching_past(light_in_view(near) & off_face, band(near)) & off_face);
  cv::Mat background;
  const int side = std::max(3, static_cast<int>(std::lround(kPrintedLineMm / mm_per_px)) | 1);
  cv::morphologyEx(edges, background, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {side, side}));
  const cv::Mat line = (edges - background) > kPrintedLineContrast * (face_level - mat_level);
  background.copyTo(edges, reaching_past(line & off_face, band(near)) & off_face);
  return result;
}

RegisteredResult run_registered_sealpath(const cv::Mat& photo, const CameraModel& camera,
                                         const RegisteredOptions& options,
                                         const std::optional<MachinePlacement>& placement) {
  vision::validate_options(options.path);
  RegisteredResult result;
  result.sighting = find_mat_markers(photo);
  result.fit = fit_table_pose(camera, photo.size(), result.sighting);
  const double h = options.part_height_mm;
  if (!std::isfinite(h) || h < 0.0 || h >= result.fit.camera_mm.z) {
    std::ostringstream message;
    message << "--part-height " << h << " mm is not between 0 and the camera's height above the table ("
            << std::lround(result.fit.camera_mm.z) << " mm, from the mat's markers)";
    throw RegistrationError(RegistrationErrorKind::kBadHeight, message.str());
  }
  // The view's scale: about the photo's own at the top face (the camera's distance over its focal
  // length), within the limits above.
  const double focal = std::sqrt(camera.camera_matrix(0, 0) * camera.camera_matrix(1, 1));
  const double native = (result.fit.camera_mm.z - h) / focal / 2;
  const double field_w = FieldMat::kFieldWidth, field_h = FieldMat::kFieldHeight;
  const double step = std::clamp(native, kFinestViewMmPerPx, kCoarsestViewMmPerPx);
  // A whole number of pixels across the field, so that field mode's mm per px is exactly `step'`.
  const int cols = static_cast<int>(std::lround(field_w / step));
  result.view_mm_per_px = field_w / cols;
  const PlaneView view = view_plane(photo, camera, result.fit.pose, {0.0, 0.0},
                                    {field_w, result.view_mm_per_px * std::round(field_h / result.view_mm_per_px)},
                                    result.view_mm_per_px, h);
  cv::Mat grey = view.image;
  if (grey.channels() != 1) cv::cvtColor(view.image, grey, grey.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  vision::SealpathOptions field_options = options.path;
  field_options.field = {field_w, result.view_mm_per_px * grey.rows};
  const TopFace top = isolate_top_face(grey, result.view_mm_per_px);
  result.field = vision::run_sealpath(top.face, field_options, top.edges);
  // The view is square-on at z = H: its field mode's mm are the field frame's.
  if (placement) {
    result.placement = placement;
    result.machine = result.field;
    result.machine.outline_mm.clear();  // the whole result in machine mm
    for (const cv::Point2d& p : result.field.outline_mm) result.machine.outline_mm.push_back(placement->to_machine(p));
    vision::plan_path(result.machine.outline_mm, options.path, result.view_mm_per_px, result.machine);
    result.start_field_mm = placement->to_field(result.machine.start_mm);
  } else {
    result.start_field_mm = result.field.start_mm;
  }
  result.start_photo_px = project_to_photo(camera, result.fit.pose, cv::Point3d(result.start_field_mm.x, result.start_field_mm.y, h));
  return result;
}

}  // namespace autoseal::registration
