// The check the mat's drawings share (draw_field_mat, sealcal mat's PNG, its PDF rendered back):
// OpenCV's own ArUco detector, with sub-pixel corners, finds exactly the mat's ids 0..3 in a
// square-on picture of the mat at `px_per_mm`, each corner within 0.5 px of where marker_corners()
// puts it on the mat.
#ifndef AUTOSEAL_TESTS_REGISTRATION_MAT_MARKERS_CHECK_H
#define AUTOSEAL_TESTS_REGISTRATION_MAT_MARKERS_CHECK_H

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"

namespace autoseal::registration::testing {

inline void expect_mat_markers_where_drawn(const cv::Mat& mat_picture, double px_per_mm, const std::string& what) {
  auto params = cv::aruco::DetectorParameters::create();
  params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  // The white square's edge is 5 mm (0.035 of the marker's perimeter) from the marker's: with OpenCV
  // 4.6's default minMarkerDistanceRate (0.05) the two squares are one group of candidates, the
  // bigger (white) one is kept and the marker lost (ids 0 and 3 at 150 DPI). Below 0.035 they are
  // told apart; at 0.02 the same marker found at two thresholds is not merged (each id twice).
  params->minMarkerDistanceRate = 0.025;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(mat_picture, cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50), corners, ids,
                           params);
  std::vector<int> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(sorted, (std::vector<int>{0, 1, 2, 3})) << what;
  for (size_t k = 0; k < ids.size(); ++k) {
    const auto expected = marker_corners(ids[k]);
    for (size_t c = 0; c < 4; ++c) {
      const cv::Point2d want = field_to_mat_pixel({expected[c].x, expected[c].y}, px_per_mm);
      EXPECT_NEAR(corners[k][c].x, want.x, 0.5) << what << ": id " << ids[k] << " corner " << c;
      EXPECT_NEAR(corners[k][c].y, want.y, 0.5) << what << ": id " << ids[k] << " corner " << c;
    }
  }
}

}  // namespace autoseal::registration::testing

#endif  // AUTOSEAL_TESTS_REGISTRATION_MAT_MARKERS_CHECK_H
