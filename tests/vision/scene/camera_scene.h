// Synthetic photos through a known camera (K, distortion, pose), for the registration tests and the
// benchmark: the field mat lying on the table, a prism-shaped part standing on it (a light machined
// top face at z = H, darker cast side walls that hide the mat behind them), and chessboard views for
// calibration. Rendered by casting a ray per sample through the real lens model, anti-aliased, with
// the truth (the top outline at z = H, the camera, the poses) alongside the image.
//
// Frames (issue 11): the field frame is the mat's (X right, Y up, mm; the table is z = 0, z up toward
// the camera). The table frame is where the camera is placed; the mat lies on the table at a
// MatPlacement (field -> table), the identity unless a test turns or shifts it.
#ifndef AUTOSEAL_TESTS_VISION_CAMERA_SCENE_H
#define AUTOSEAL_TESTS_VISION_CAMERA_SCENE_H

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "autoseal/registration/camera_model.h"

namespace autoseal::scene {

using registration::CameraModel;
using registration::TablePose;

// Preset cameras: square pixels, the principal point a little off the image centre (as real ones are).
CameraModel webcam_1280x960();  // about 70 degrees across, strong barrel distortion (k1 = -0.3)
CameraModel camera_12mp();      // 4000 x 3000, about 60 degrees across, mild distortion
CameraModel camera_320x240();   // about 60 degrees across, moderate barrel distortion

// A camera at `position_mm` (table frame) looking straight down with the image's up toward +Y, then
// turned by `yaw_deg` about the vertical (counter-clockwise seen from above) and tilted: the optical
// axis leans `tilt_toward_y_deg` toward +Y, then `tilt_toward_x_deg` toward +X. Returns table -> camera.
TablePose pose_looking_down(cv::Point3d position_mm, double tilt_toward_y_deg = 0.0,
                            double tilt_toward_x_deg = 0.0, double yaw_deg = 0.0);

// A camera at `position_mm` aimed at `target_mm` (table frame), the image's up toward +Y as nearly as
// the aim allows, then turned by `yaw_deg` about the optical axis. Returns table -> camera.
TablePose pose_looking_at(cv::Point3d position_mm, cv::Point3d target_mm, double yaw_deg = 0.0);

// The camera's centre in the frame that `pose` maps to the camera.
cv::Point3d camera_centre(const TablePose& pose);

// Where the mat lies on the table: p_table = Rz(rotation_deg) * p_field + translation_mm.
struct MatPlacement {
  cv::Point2d translation_mm{0.0, 0.0};
  double rotation_deg = 0.0;  // counter-clockwise seen from above
};

// field -> camera, from table -> camera and the mat's placement (field -> table).
TablePose field_to_camera(const TablePose& table_to_camera, const MatPlacement& mat);

// The mat's picture: it covers the mat exactly (500 x 400 mm); pixel (0, 0)'s top-left corner is at
// field (-50, +50), rows run toward -Y. CV_8UC1 or CV_8UC3 (rendered in grey).
struct MatTexture {
  cv::Mat image;
  double px_per_mm = 0.0;
};

// The printed mat (registration::draw_field_mat, the one sealcal prints) as a texture.
MatTexture field_mat_texture(double px_per_mm);

// A bore in the top face, drawn flat: a dark disc with a bright chamfer ring.
struct Bore {
  cv::Point2d centre_mm;
  double radius_mm = 10.0;
};

// A prism standing on the table: `outline_mm` (field frame, closed: the last point joins the first,
// either orientation, simple) extruded from z = 0 to z = height_mm.
struct PrismPart {
  std::vector<cv::Point2d> outline_mm;
  double height_mm = 100.0;
  std::vector<Bore> bores;    // in the top face, field mm
  double top_level = 185.0;   // grey of the machined top face
  double wall_level = 110.0;  // grey of the cast side walls before shading by their orientation
  double texture = 6.0;       // amplitude of both surfaces' texture, grey levels
};

struct CameraSceneOptions {
  CameraModel camera;         // camera_matrix, distortion (4, 5 or 8 coefficients), image_size
  TablePose table_to_camera;  // e.g. pose_looking_down(...)
  MatTexture mat;
  MatPlacement mat_placement;
  std::optional<PrismPart> part;
  double table_level = 120.0;  // grey of the table around the mat
  double light = 1.0;          // overall exposure
  double vignetting = 0.15;    // fall-off toward the image corners
  double blur_sigma_px = 0.5;  // lens softness
  int supersampling = 4;       // s x s samples in every pixel that holds an edge
  double noise_sigma = 2.0;    // sensor noise, grey levels
  int jpeg_quality = 0;        // 0: no JPEG round trip
  uint64_t seed = 1;
};

// What each pixel centre sees (the `surface` image of a CameraScene).
enum class Surface : uint8_t { kNothing = 0, kTable = 1, kMat = 2, kTop = 3, kWall = 4 };

struct CameraScene {
  cv::Mat image;    // CV_8UC3, camera.image_size
  cv::Mat surface;  // CV_8UC1: Surface at each pixel centre
  std::vector<cv::Point2d> top_outline_mm;  // field frame, at z = part_height_mm (the part's outline)
  double part_height_mm = 0.0;              // 0 without a part
  CameraModel camera;
  TablePose field_to_camera;  // what a fit of the mat's markers recovers
  TablePose table_to_camera;
  MatPlacement mat_placement;
};

// Throws std::invalid_argument, naming the option, for inputs it cannot render (an empty texture,
// a part at or above the camera, a camera model it does not support, ...).
CameraScene render_camera_scene(const CameraSceneOptions& options);

// A printed chessboard of `inner_corners` (cols x rows) and `square_mm` squares with a one-square white
// margin. Its frame: origin at the first inner corner, X along a row, Y along a column, z = 0 the
// paper, z pointing away from a camera that sees it upright (rvec = 0 faces the camera).
struct ChessboardOptions {
  cv::Size inner_corners{9, 6};
  double square_mm = 25.0;
  double background_level = 60.0;  // what is behind the board
  double light = 1.0;
  double blur_sigma_px = 0.5;
  int supersampling = 4;
  double noise_sigma = 2.0;
  int jpeg_quality = 0;
  uint64_t seed = 1;
};

struct ChessboardView {
  cv::Mat image;                          // CV_8UC3
  std::vector<cv::Point3f> object_points; // inner corners, row by row: (c * square, r * square, 0)
  std::vector<cv::Point2f> image_points;  // their true projections, same order
  bool all_visible = false;               // every inner corner in front of the camera and in the image
};

ChessboardView render_chessboard_view(const CameraModel& camera, const TablePose& board_to_camera,
                                      const ChessboardOptions& options);

// A board pose for calibration views: the board's centre on the ray through `centre_px`, at
// `distance_mm` from the camera, facing it and then tilted about the camera's x axis (top away for
// positive `tilt_x_deg`), its y axis, and turned by `roll_deg` about the optical axis.
TablePose board_pose_in_view(const CameraModel& camera, const ChessboardOptions& board, cv::Point2d centre_px,
                             double distance_mm, double tilt_x_deg, double tilt_y_deg, double roll_deg);

// Points of the pose's frame projected through the camera (cv::projectPoints).
std::vector<cv::Point2d> project_points(const CameraModel& camera, const TablePose& pose,
                                        const std::vector<cv::Point3d>& points);

}  // namespace autoseal::scene

#endif  // AUTOSEAL_TESTS_VISION_CAMERA_SCENE_H
