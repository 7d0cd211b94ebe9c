// Real photos nobody here drew (Debian's opencv-doc samples): no crash, and either a closed path or a
// clear VisionError, for every one.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "autoseal/vision/lattice.h"
#include "autoseal/vision/photo.h"
#include "autoseal/vision/pipeline.h"
#include "autoseal/vision/vision_error.h"

namespace autoseal::vision {
namespace {

namespace fs = std::filesystem;

const fs::path kData = "/usr/share/doc/opencv-doc/examples/data";

class RealPhoto : public ::testing::TestWithParam<std::string> {};

TEST_P(RealPhoto, ClosedPathOrClearError) {
  const fs::path path = kData / GetParam();
  if (!fs::exists(path)) {
    GTEST_SKIP() << path << " is missing: install Debian's opencv-doc (scripts/bootstrap does)";
  }
  const cv::Mat grey = load_grayscale(path);
  for (const Method method : {Method::kContour, Method::kPaper}) {
    SealpathOptions options;
    options.method = method;
    options.field = FieldSize{400.0, 400.0 * grey.rows / grey.cols};  // the photo's own aspect
    try {
      const SealpathResult result = run_sealpath(grey, options);
      ASSERT_GE(result.codes.size(), 4u);
      const std::vector<LatticePoint> points = integrate_codes(result.lattice.front(), result.codes);
      EXPECT_EQ(points.back(), points.front());
      for (const DirectionCode code : result.codes) EXPECT_NE(code, DirectionCode::kStop);
      std::printf("[ %-14s %-7s ] closed path, %zu codes\n", GetParam().c_str(), to_string(method), result.codes.size());
    } catch (const VisionError& error) {
      EXPECT_GT(std::string(error.what()).size(), 10u);
      std::printf("[ %-14s %-7s ] %s: %s\n", GetParam().c_str(), to_string(method), to_string(error.kind()), error.what());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(OpenCvDoc, RealPhoto,
                         ::testing::Values("box.png", "pic1.png", "pic2.png", "pic3.png", "pic4.png", "pic5.png",
                                           "pic6.png", "blox.jpg", "apple.jpg", "orange.jpg", "smarties.png",
                                           "detect_blob.png", "lena.jpg", "baboon.jpg", "HappyFish.jpg"),
                         [](const ::testing::TestParamInfo<std::string>& param_info) {
                           std::string name = param_info.param;
                           for (char& c : name) if (c == '.') c = '_';
                           return name;
                         });

}  // namespace
}  // namespace autoseal::vision
