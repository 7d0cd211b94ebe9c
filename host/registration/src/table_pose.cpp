#include "autoseal/registration/table_pose.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/registration/field_mat.h"

namespace autoseal::registration {

namespace {

// Photos larger than this (longest side, px) are searched for markers at an integer reduction.
constexpr int kSearchSidePx = 1600;

cv::Mat grey_of(const cv::Mat& photo) {
  if (photo.channels() == 1) return photo;
  cv::Mat grey;
  cv::cvtColor(photo, grey, photo.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return grey;
}

double edge_px(const std::array<cv::Point2d, 4>& c, int i) { return cv::norm(c[static_cast<size_t>(i)] - c[static_cast<size_t>((i + 1) % 4)]); }

// Refines the four corners on the full photo. The window's half-size keeps it on the marker: less
// than the white margin outside (5 mm) and the black border cell inside (6 mm), measured on the
// marker's shortest edge in this photo.
void refine_corners(const cv::Mat& grey, MarkerSighting& marker) {
  double shortest = edge_px(marker.corners_px, 0);
  for (int i = 1; i < 4; ++i) shortest = std::min(shortest, edge_px(marker.corners_px, i));
  const double margin_mm = (FieldMat::kMarkerMargin - FieldMat::kMarkerSide) / 2;
  const double margin_px = shortest * std::min(margin_mm, FieldMat::kMarkerCell) / FieldMat::kMarkerSide;
  const int half = std::clamp(static_cast<int>(std::floor(0.6 * margin_px)), 1, 10);
  std::vector<cv::Point2f> points;
  for (const cv::Point2d& p : marker.corners_px) points.emplace_back(static_cast<float>(p.x), static_cast<float>(p.y));
  cv::cornerSubPix(grey, points, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 0.005));
  for (size_t i = 0; i < 4; ++i) {
    // A corner that moved farther than the window is not trusted: keep the detector's.
    const cv::Point2d refined(points[i].x, points[i].y);
    if (cv::norm(refined - marker.corners_px[i]) <= half) marker.corners_px[i] = refined;
  }
}

cv::Matx33d rotation_of(const TablePose& pose) {
  cv::Matx33d r;
  cv::Rodrigues(pose.rvec, r);
  return r;
}

}  // namespace

MatSighting find_mat_markers(const cv::Mat& photo) {
  CV_Assert(!photo.empty());
  const cv::Mat grey = grey_of(photo);
  const int longest = std::max(grey.cols, grey.rows);
  const int reduction = std::max(1, (longest + kSearchSidePx - 1) / kSearchSidePx);
  cv::Mat search = grey;
  if (reduction > 1) {
    cv::resize(grey, search, cv::Size(grey.cols / reduction, grey.rows / reduction), 0, 0, cv::INTER_AREA);
  }
  const cv::Ptr<cv::aruco::Dictionary> dictionary =
      cv::aruco::getPredefinedDictionary(static_cast<cv::aruco::PREDEFINED_DICTIONARY_NAME>(FieldMat::kDictionary));
  const cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  // The white square's edge is 5 mm outside the marker's, 0.035 of its perimeter: with OpenCV's
  // default 0.05 the two count as one candidate and the white one is kept, losing the marker.
  parameters->minMarkerDistanceRate = 0.025;
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(search, dictionary, corners, ids, parameters);

  MatSighting sighting;
  std::array<int, FieldMat::kMarkerCount> seen{};
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] >= 0 && ids[i] < FieldMat::kMarkerCount) ++seen[static_cast<size_t>(ids[i])];
  }
  for (int id = 0; id < FieldMat::kMarkerCount; ++id) {
    // A marker seen twice is not the mat's (a second print, a reflection): it counts as missing.
    if (seen[static_cast<size_t>(id)] != 1) {
      sighting.missing_ids.push_back(id);
      continue;
    }
    const size_t at = static_cast<size_t>(std::find(ids.begin(), ids.end(), id) - ids.begin());
    MarkerSighting marker;
    marker.id = id;
    for (size_t k = 0; k < 4; ++k) {
      // Pixel centres: search pixel u covers full pixels [u r, u r + r).
      marker.corners_px[k] = cv::Point2d((double{corners[at][k].x} + 0.5) * reduction - 0.5,
                                         (double{corners[at][k].y} + 0.5) * reduction - 0.5);
    }
    refine_corners(grey, marker);
    sighting.markers.push_back(marker);
  }
  return sighting;
}

cv::Point2d project_to_photo(const CameraModel& camera, const TablePose& pose, const cv::Point3d& field_mm) {
  return project_to_photo(camera, pose, std::vector<cv::Point3d>{field_mm}).front();
}

std::vector<cv::Point2d> project_to_photo(const CameraModel& camera, const TablePose& pose,
                                          const std::vector<cv::Point3d>& field_mm) {
  std::vector<cv::Point2d> px;
  if (field_mm.empty()) return px;
  cv::projectPoints(field_mm, pose.rvec, pose.tvec, camera.camera_matrix, camera.distortion, px);
  return px;
}

PoseFit fit_table_pose(const CameraModel& camera, cv::Size photo_size, const MatSighting& sighting,
                       double max_rms_px) {
  if (photo_size != camera.image_size) {
    std::ostringstream message;
    message << "the photo is " << photo_size.width << " x " << photo_size.height << " px but the camera was calibrated at "
            << camera.image_size.width << " x " << camera.image_size.height
            << " px (another camera, or a resized or cropped photo?)";
    throw RegistrationError(RegistrationErrorKind::kSizeMismatch, message.str());
  }
  if (sighting.markers.size() < 3) {
    std::ostringstream message;
    message << "registration failed: " << sighting.markers.size() << " of the mat's 4 markers found, at least 3 needed; missing id";
    message << (sighting.missing_ids.size() == 1 ? " " : "s ");
    for (size_t i = 0; i < sighting.missing_ids.size(); ++i) message << (i ? ", " : "") << sighting.missing_ids[i];
    message << " (covered, out of the picture, in glare or out of focus?)";
    throw RegistrationError(RegistrationErrorKind::kMarkersMissing, message.str());
  }
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const MarkerSighting& m : sighting.markers) {
    const std::array<cv::Point3d, 4> corners = marker_corners(m.id);
    object.insert(object.end(), corners.begin(), corners.end());
    image.insert(image.end(), m.corners_px.begin(), m.corners_px.end());
  }
  PoseFit fit;
  cv::Mat rvec, tvec;
  if (!cv::solvePnP(object, image, camera.camera_matrix, camera.distortion, rvec, tvec, false, cv::SOLVEPNP_SQPNP)) {
    throw RegistrationError(RegistrationErrorKind::kBadPoseFit, "registration failed: no pose of the mat fits its markers");
  }
  cv::solvePnPRefineLM(object, image, camera.camera_matrix, camera.distortion, rvec, tvec);
  fit.pose.rvec = cv::Vec3d(rvec.reshape(1, 3));
  fit.pose.tvec = cv::Vec3d(tvec.reshape(1, 3));
  fit.markers_used = static_cast<int>(sighting.markers.size());

  const std::vector<cv::Point2d> reprojected = project_to_photo(camera, fit.pose, object);
  double sum = 0.0;
  for (size_t m = 0; m < sighting.markers.size(); ++m) {
    double marker_sum = 0.0;
    for (size_t k = 0; k < 4; ++k) {
      const cv::Point2d d = reprojected[4 * m + k] - image[4 * m + k];
      marker_sum += d.dot(d);
    }
    sum += marker_sum;
    fit.marker_rms_px.push_back(std::sqrt(marker_sum / 4));
  }
  fit.rms_px = std::sqrt(sum / static_cast<double>(image.size()));

  const cv::Matx33d r = rotation_of(fit.pose);
  const cv::Vec3d centre = -(r.t() * fit.pose.tvec);
  fit.camera_mm = cv::Point3d(centre[0], centre[1], centre[2]);
  const cv::Vec3d axis = r.t() * cv::Vec3d(0, 0, 1);  // the optical axis in the field frame
  fit.tilt_deg = std::acos(std::clamp(-axis[2], -1.0, 1.0)) * 180.0 / CV_PI;
  if (fit.camera_mm.z <= 0.0) {
    throw RegistrationError(RegistrationErrorKind::kBadPoseFit,
                            "registration failed: the markers' fit puts the camera below the table (a mirrored or "
                            "misprinted mat?)");
  }
  if (!(fit.rms_px <= max_rms_px)) {
    std::ostringstream message;
    message.precision(3);
    message << "registration failed: the markers fit one flat mat only to " << fit.rms_px << " px RMS (at most "
            << max_rms_px << " px): the camera moved during the shot, or the mat is not flat";
    throw RegistrationError(RegistrationErrorKind::kBadPoseFit, message.str());
  }
  return fit;
}

std::vector<cv::Point2d> back_project(const CameraModel& camera, const PoseFit& fit,
                                      const std::vector<cv::Point2d>& photo_px, double z_mm) {
  if (!std::isfinite(z_mm) || z_mm < 0.0 || z_mm >= fit.camera_mm.z) {
    std::ostringstream message;
    message << "a height of " << z_mm << " mm is not between 0 and the camera's height above the table ("
            << fit.camera_mm.z << " mm)";
    throw RegistrationError(RegistrationErrorKind::kBadHeight, message.str());
  }
  std::vector<cv::Point2d> normalized;
  std::vector<cv::Point2d> field;
  if (photo_px.empty()) return field;
  cv::undistortPoints(photo_px, normalized, camera.camera_matrix, camera.distortion, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  const cv::Matx33d rt = rotation_of(fit.pose).t();
  const cv::Vec3d c(fit.camera_mm.x, fit.camera_mm.y, fit.camera_mm.z);
  field.reserve(photo_px.size());
  for (const cv::Point2d& n : normalized) {
    const cv::Vec3d d = rt * cv::Vec3d(n.x, n.y, 1.0);
    // The ray c + s d meets z = z_mm where s = (z_mm - c.z) / d.z; a ray that does not go down
    // toward the table cannot meet it in front of the camera.
    const double s = d[2] < 0.0 ? (z_mm - c[2]) / d[2] : -1.0;
    field.emplace_back(s > 0.0 ? cv::Point2d(c[0] + s * d[0], c[1] + s * d[1])
                               : cv::Point2d(std::nan(""), std::nan("")));
  }
  return field;
}

}  // namespace autoseal::registration
