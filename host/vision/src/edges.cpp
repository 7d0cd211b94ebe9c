#include "autoseal/vision/edges.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace autoseal::vision {

namespace {

constexpr double kStepPeakPerContrast = 2.5;  // Sobel-L2 peak / step height after sigma ~1.2 px blur
constexpr double kHighFractionOfPeak = 0.4;
constexpr double kHighOverNoise = 4.0;
constexpr double kLowOverNoise = 2.0;
constexpr double kLowOverHigh = 0.4;
constexpr double kMinimumHigh = 20.0;  // a step of about 8 grey levels: below it nothing is a part

double median_gradient(const cv::Mat& dx, const cv::Mat& dy) {
  constexpr int kBins = 4096;
  std::vector<int> histogram(kBins, 0);
  for (int y = 0; y < dx.rows; ++y) {
    const short* gx = dx.ptr<short>(y);
    const short* gy = dy.ptr<short>(y);
    for (int x = 0; x < dx.cols; ++x) {
      const double magnitude = std::sqrt(double(gx[x]) * gx[x] + double(gy[x]) * gy[x]);
      const int bin = std::min(kBins - 1, static_cast<int>(magnitude));
      ++histogram[static_cast<size_t>(bin)];
    }
  }
  const long half = (static_cast<long>(dx.rows) * dx.cols) / 2;
  long seen = 0;
  for (int bin = 0; bin < kBins; ++bin) {
    seen += histogram[static_cast<size_t>(bin)];
    if (seen > half) {
      return bin + 0.5;
    }
  }
  return kBins;
}

}  // namespace

cv::Mat smooth_for_edges(const cv::Mat& grey) {
  cv::Mat smoothed;
  cv::GaussianBlur(grey, smoothed, cv::Size(5, 5), 1.0, 1.0, cv::BORDER_REPLICATE);
  return smoothed;
}

CannyThresholds auto_canny_thresholds(const cv::Mat& smoothed, const cv::Mat& dx, const cv::Mat& dy,
                                      double* contrast, double* noise_median) {
  cv::Mat split;
  const double otsu = cv::threshold(smoothed, split, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  (void)otsu;
  const cv::Scalar bright = cv::mean(smoothed, split);
  cv::Mat dark_mask;
  cv::bitwise_not(split, dark_mask);
  const cv::Scalar dark = cv::mean(smoothed, dark_mask);
  const double c = std::max(0.0, bright[0] - dark[0]);
  const double noise = median_gradient(dx, dy);
  CannyThresholds thresholds;
  thresholds.high = std::max({kHighFractionOfPeak * kStepPeakPerContrast * c, kHighOverNoise * noise, kMinimumHigh});
  thresholds.low = std::max(kLowOverHigh * thresholds.high, kLowOverNoise * noise);
  thresholds.low = std::min(thresholds.low, thresholds.high);
  if (contrast != nullptr) {
    *contrast = c;
  }
  if (noise_median != nullptr) {
    *noise_median = noise;
  }
  return thresholds;
}

EdgeMap detect_edges(const cv::Mat& grey, std::optional<CannyThresholds> given) {
  CV_Assert(grey.type() == CV_8UC1);
  EdgeMap map;
  const cv::Mat smoothed = smooth_for_edges(grey);
  cv::Mat dx;
  cv::Mat dy;
  cv::Sobel(smoothed, dx, CV_16S, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
  cv::Sobel(smoothed, dy, CV_16S, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
  if (given) {
    map.thresholds = *given;
  } else {
    map.thresholds = auto_canny_thresholds(smoothed, dx, dy, &map.contrast, &map.noise_median);
  }
  cv::Canny(dx, dy, map.edges, map.thresholds.low, map.thresholds.high, true);
  return map;
}

}  // namespace autoseal::vision
