// Stage 2: Gaussian smoothing + Canny, with the hysteresis thresholds derived from the image when the
// user gives none (see docs/vision.md, "Canny thresholds").
#ifndef AUTOSEAL_VISION_EDGES_H
#define AUTOSEAL_VISION_EDGES_H

#include <optional>

#include <opencv2/core.hpp>

namespace autoseal::vision {

// Thresholds on the L2 magnitude of the 3x3 Sobel gradient of the smoothed image (OpenCV's Canny
// with L2gradient = true uses the same units).
struct CannyThresholds {
  double low = 0.0;
  double high = 0.0;
};

struct EdgeMap {
  cv::Mat edges;  // CV_8UC1, 255 on edge pixels
  CannyThresholds thresholds;
  double contrast = 0.0;      // part/background grey-level difference the thresholds came from
  double noise_median = 0.0;  // median gradient magnitude (the flat-area noise level)
};

// The smoothing applied before Sobel/Canny: 5x5 Gaussian, sigma 1 px.
cv::Mat smooth_for_edges(const cv::Mat& grey);

// Thresholds from a smoothed grey image and its Sobel derivatives (CV_16S):
//   C = difference of the two class means of Otsu's split of the grey levels (part vs background);
//   the expected gradient peak of a blurred step of contrast C is about 2.5 * C;
//   high = max(0.4 * 2.5 * C, 4 * median |grad|, 20), low = max(0.4 * high, 2 * median |grad|).
// The median term keeps sensor noise (Rayleigh-distributed gradients) out of the strong edges.
CannyThresholds auto_canny_thresholds(const cv::Mat& smoothed, const cv::Mat& dx, const cv::Mat& dy,
                                      double* contrast = nullptr, double* noise_median = nullptr);

// Smooth, Sobel once, thresholds (given or automatic), Canny (L2 gradient) from the same derivatives.
EdgeMap detect_edges(const cv::Mat& grey, std::optional<CannyThresholds> given = std::nullopt);

}  // namespace autoseal::vision

#endif  // AUTOSEAL_VISION_EDGES_H
