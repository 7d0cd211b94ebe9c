// The field mat the user prints and lays on the table (issue 11's conventions, exact): 500 x 400 mm
// in the field frame (origin at the field's top-left corner, X right, Y up, mm), the 400 x 300 mm
// field's border as a thin light line, four ArUco markers of DICT_4X4_50 near its corners. This is
// the one definition of the mat: sealcal draws it from here, and the marker finder and the tests'
// renderer place the markers from here.
#ifndef AUTOSEAL_REGISTRATION_FIELD_MAT_H
#define AUTOSEAL_REGISTRATION_FIELD_MAT_H

#include <array>

#include <opencv2/core.hpp>

namespace autoseal::registration {

struct FieldMat {
  // The mat's extent in the field frame, mm.
  static constexpr double kMinX = -50.0, kMaxX = 450.0;
  static constexpr double kMinY = -350.0, kMaxY = 50.0;
  // The field inside it: x in [0, 400], y in [-300, 0].
  static constexpr double kFieldWidth = 400.0, kFieldHeight = 300.0;
  // ArUco dictionary (cv::aruco::DICT_4X4_50) and the markers: id i is centred at kMarkerCentre[i].
  static constexpr int kDictionary = 0;  // cv::aruco::DICT_4X4_50
  static constexpr int kMarkerCount = 4;
  static constexpr double kMarkerSide = 36.0;   // the black square, border included: 6 x 6 cells
  static constexpr double kMarkerCell = 6.0;
  static constexpr double kMarkerMargin = 46.0; // the white square around it
  static constexpr std::array<std::array<double, 2>, kMarkerCount> kMarkerCentre = {{
      {{-25.0, 25.0}}, {{425.0, 25.0}}, {{425.0, -325.0}}, {{-25.0, -325.0}}}};
};

// Marker `id`'s four corners in the field frame (z = 0), in OpenCV's order: corner 0 is the
// marker's top-left (cx - 18, cy + 18), then clockwise as seen from above (the camera).
std::array<cv::Point3d, 4> marker_corners(int id);

}  // namespace autoseal::registration

#endif  // AUTOSEAL_REGISTRATION_FIELD_MAT_H
