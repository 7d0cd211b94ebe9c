// One test group per pipeline stage: load, edges, paper method (with the paper's worked example),
// contour part choice and refinement, field frame, inset, lattice resampling and codes.
#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>
#include <functional>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/vision/contour_method.h"
#include "autoseal/vision/edges.h"
#include "autoseal/vision/field_frame.h"
#include "autoseal/vision/inset.h"
#include "autoseal/vision/lattice.h"
#include "autoseal/vision/paper_method.h"
#include "autoseal/vision/photo.h"
#include "autoseal/vision/pipeline.h"
#include "autoseal/vision/vision_error.h"
#include "scene/scene.h"

namespace autoseal::vision {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("vision_stages_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

VisionErrorKind kind_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const VisionError& e) {
    return e.kind();
  }
  ADD_FAILURE() << "no VisionError";
  return VisionErrorKind::kBadOption;
}

// ---- Stage 1: load ----

TEST(LoadStage, ReadsGreyColour16BitAndTiff) {
  const fs::path dir = temp_dir();
  cv::Mat colour(60, 80, CV_8UC3, cv::Scalar(10, 200, 30));
  cv::imwrite((dir / "c.png").string(), colour);
  cv::Mat g = load_grayscale(dir / "c.png");
  EXPECT_EQ(g.type(), CV_8UC1);
  EXPECT_NEAR(g.at<uchar>(0, 0), 0.114 * 10 + 0.587 * 200 + 0.299 * 30, 2);
  cv::Mat sixteen(60, 80, CV_16UC1, cv::Scalar(4095));  // a 12-bit sensor in a 16-bit file
  sixteen(cv::Rect(0, 0, 10, 10)).setTo(0);
  cv::imwrite((dir / "s.tiff").string(), sixteen);
  g = load_grayscale(dir / "s.tiff");
  EXPECT_EQ(g.type(), CV_8UC1);
  EXPECT_EQ(g.at<uchar>(30, 40), 255);
  EXPECT_EQ(g.at<uchar>(0, 0), 0);
  cv::imwrite((dir / "b.bmp").string(), colour);
  EXPECT_EQ(load_grayscale(dir / "b.bmp").size(), cv::Size(80, 60));
}

TEST(LoadStage, HonoursExifOrientation) {
  cv::Mat image(40, 100, CV_8UC1, cv::Scalar(0));
  image(cv::Rect(0, 0, 20, 40)).setTo(255);  // bright band on the left
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", image, jpeg);
  // APP1 Exif segment, big-endian TIFF, one IFD entry: Orientation (0x0112) = 6 (rotate 90 CW).
  const std::vector<uchar> app1 = {0xFF, 0xE1, 0x00, 0x22, 'E', 'x', 'i', 'f', 0, 0, 'M', 'M', 0, 0x2A, 0, 0, 0, 8,
                                   0, 1, 0x01, 0x12, 0, 3, 0, 0, 0, 1, 0, 6, 0, 0, 0, 0, 0, 0};
  jpeg.insert(jpeg.begin() + 2, app1.begin(), app1.end());
  const fs::path path = temp_dir() / "rotated.jpg";
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size()));
  const cv::Mat g = load_grayscale(path);
  ASSERT_EQ(g.size(), cv::Size(40, 100));  // rotated: portrait
  EXPECT_GT(g.at<uchar>(5, 20), 200);      // the left band is now at the top
  EXPECT_LT(g.at<uchar>(90, 20), 50);
}

TEST(LoadStage, RefusesMissingEmptyTruncatedAndNonImages) {
  const fs::path dir = temp_dir();
  EXPECT_EQ(kind_of([&] { load_grayscale(dir / "absent.jpg"); }), VisionErrorKind::kUnreadableInput);
  EXPECT_EQ(kind_of([&] { load_grayscale(dir); }), VisionErrorKind::kUnreadableInput);
  std::ofstream(dir / "empty.jpg").close();
  EXPECT_EQ(kind_of([&] { load_grayscale(dir / "empty.jpg"); }), VisionErrorKind::kUnreadableInput);
  std::ofstream(dir / "text.png") << "this is not a picture";
  EXPECT_EQ(kind_of([&] { load_grayscale(dir / "text.png"); }), VisionErrorKind::kUnreadableInput);
  std::vector<uchar> jpeg;
  cv::Mat noise(240, 320, CV_8UC1);
  cv::randu(noise, 0, 255);
  cv::imencode(".jpg", noise, jpeg);
  std::ofstream(dir / "cut.jpg", std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), static_cast<std::streamsize>(jpeg.size() / 2));
  EXPECT_EQ(kind_of([&] { load_grayscale(dir / "cut.jpg"); }), VisionErrorKind::kUnreadableInput);
  std::vector<uchar> png;
  cv::imencode(".png", noise, png);
  std::ofstream(dir / "cut.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size() / 2));
  EXPECT_EQ(kind_of([&] { load_grayscale(dir / "cut.png"); }), VisionErrorKind::kUnreadableInput);
}

// ---- Stage 2: edges ----

TEST(EdgeStage, ThresholdsFollowContrastAndIgnoreNoise) {
  cv::Mat bright(240, 320, CV_8UC1, cv::Scalar(30));
  cv::rectangle(bright, cv::Rect(80, 60, 160, 120), cv::Scalar(180), cv::FILLED);
  cv::Mat dim(240, 320, CV_8UC1, cv::Scalar(8));
  cv::rectangle(dim, cv::Rect(80, 60, 160, 120), cv::Scalar(45), cv::FILLED);
  const EdgeMap b = detect_edges(bright);
  const EdgeMap d = detect_edges(dim);
  EXPECT_NEAR(b.contrast, 150, 10);
  EXPECT_NEAR(d.contrast, 37, 5);
  EXPECT_GT(b.thresholds.high, 3 * d.thresholds.high);
  EXPECT_LE(b.thresholds.low, b.thresholds.high);
  // Both find the whole rectangle outline (about 2 * (160 + 120) edge pixels) and nothing else.
  for (const EdgeMap* m : {&b, &d}) {
    const int count = cv::countNonZero(m->edges);
    EXPECT_GT(count, 500);
    EXPECT_LT(count, 700);
  }
  cv::Mat flat_noise(240, 320, CV_8UC1);
  cv::randn(flat_noise, 40, 6);
  const EdgeMap n = detect_edges(flat_noise);
  EXPECT_LT(cv::countNonZero(n.edges), 50) << "noise alone must not give edges";
}

TEST(EdgeStage, GivenThresholdsAreUsed) {
  cv::Mat image(100, 100, CV_8UC1, cv::Scalar(0));
  cv::circle(image, {50, 50}, 30, cv::Scalar(100), cv::FILLED);
  const EdgeMap m = detect_edges(image, CannyThresholds{5000, 6000});
  EXPECT_EQ(m.thresholds.high, 6000);
  EXPECT_EQ(cv::countNonZero(m.edges), 0);
}

// ---- Stage 3: the paper's method ----

// The outline of the paper's Figure 6 as far as the text gives it: 2,7; 3,6; 4,5; 4,4; 5,3; 6,3 ...
// 3,12; 3,11; 3,10; 2,9; 2,8, completed symmetrically, drawn one pixel thin.
cv::Mat figure6_edges() {
  const std::vector<cv::Point> outline = {{2, 7},  {3, 6},  {4, 5},  {4, 4},  {5, 3},  {6, 3},  {7, 3},  {8, 3},
                                          {9, 3},  {10, 3}, {11, 4}, {12, 5}, {12, 6}, {12, 7}, {12, 8}, {12, 9},
                                          {11, 10}, {10, 11}, {9, 12}, {8, 12}, {7, 12}, {6, 12}, {5, 12}, {4, 12},
                                          {3, 12}, {3, 11}, {3, 10}, {2, 9},  {2, 8}};
  cv::Mat edges(16, 16, CV_8UC1, cv::Scalar(0));
  for (const cv::Point& p : outline) edges.at<uchar>(p) = 255;
  return edges;
}

TEST(PaperMethod, WorkedExampleOfSectionIIE) {
  const cv::Mat edges = figure6_edges();
  const ProjectionBox box = localise_by_projection(edges);
  EXPECT_EQ(box.x1, 2);
  EXPECT_EQ(box.x2, 12);
  EXPECT_EQ(box.y1, 3);
  EXPECT_EQ(box.y2, 12);
  const std::vector<cv::Point> ring = connect_pixels(quadrant_scan(edges, box));
  ASSERT_GE(ring.size(), 10u);
  const std::vector<cv::Point> head = {{2, 7}, {3, 6}, {4, 5}, {4, 4}, {5, 3}, {6, 3}};
  const std::vector<cv::Point> tail = {{3, 12}, {3, 11}, {3, 10}, {2, 9}, {2, 8}};
  EXPECT_EQ(std::vector<cv::Point>(ring.begin(), ring.begin() + 6), head);
  EXPECT_EQ(std::vector<cv::Point>(ring.end() - 5, ring.end()), tail);
  // Pixel rows grow downwards; the lattice is Y up: (x, y) -> (x, -y) as the paper's step 6.
  std::vector<LatticePoint> lattice;
  for (const cv::Point& p : ring) lattice.emplace_back(p.x, -p.y);
  const std::vector<DirectionCode> codes = codes_for_ring(lattice);
  const std::vector<int> first = {3, 3, 2, 3, 4};
  const std::vector<int> last = {8, 2, 2, 1, 2, 2};
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(to_value(codes[i]), first[i]) << i;
  for (size_t i = 0; i < last.size(); ++i) EXPECT_EQ(to_value(codes[codes.size() - last.size() + i]), last[i]) << i;
  EXPECT_EQ(codes.size(), 29u);
}

TEST(PaperMethod, ConnectorFillsJumpsDiagonallyFirst) {
  const std::vector<cv::Point> ring = connect_pixels({{0, 0}, {3, 1}, {3, 4}, {0, 4}});
  const std::vector<cv::Point> expected = {{0, 0}, {1, 1}, {2, 1}, {3, 1}, {3, 2}, {3, 3}, {3, 4}, {2, 4}, {1, 4},
                                           {0, 4}, {0, 3}, {0, 2}, {0, 1}};
  EXPECT_EQ(ring, expected);
}

TEST(PaperMethod, ProjectionsIgnoreSingleStrayPixels) {
  cv::Mat edges(50, 50, CV_8UC1, cv::Scalar(0));
  cv::rectangle(edges, cv::Rect(10, 12, 20, 15), cv::Scalar(255), 1);
  edges.at<uchar>(45, 45) = 255;  // one noise pixel: below xi
  const ProjectionBox box = localise_by_projection(edges);
  EXPECT_EQ(box.x2, 29);
  EXPECT_EQ(box.y2, 26);
}

// ---- Stage 4: contour method ----

TEST(ContourMethod, ClosingBridgesSmallGapsOnly) {
  cv::Mat edges(100, 100, CV_8UC1, cv::Scalar(0));
  cv::rectangle(edges, cv::Rect(20, 20, 60, 60), cv::Scalar(255), 1);
  edges(cv::Rect(48, 20, 2, 1)).setTo(0);  // a 2 px gap in the top edge
  EXPECT_FALSE(choose_part(close_edge_gaps(edges, 0)).closed);
  PartRules rules;
  rules.grown_by = 2;
  const PartOutline part = choose_part(close_edge_gaps(edges, 2), rules);
  EXPECT_TRUE(part.closed);
  // Shrunk back onto the edge line: the contour runs along the rectangle's pixels.
  EXPECT_EQ(cv::boundingRect(part.contour), cv::Rect(20, 20, 60, 60));
}

TEST(ContourMethod, ChoosesTheLargestOuterRegionAndIgnoresInnerEdgesAndStrays) {
  cv::Mat edges(200, 200, CV_8UC1, cv::Scalar(0));
  cv::rectangle(edges, cv::Rect(30, 30, 120, 100), cv::Scalar(255), 1);    // part
  cv::circle(edges, {80, 80}, 20, cv::Scalar(255), 1);                      // a bore inside
  cv::line(edges, {40, 120}, {140, 120}, cv::Scalar(255), 1);               // a rib inside
  cv::circle(edges, {178, 178}, 12, cv::Scalar(255), 1);                    // a washer outside
  const PartOutline part = choose_part(edges);
  ASSERT_TRUE(part.closed);
  const cv::Rect bounds = cv::boundingRect(part.contour);
  EXPECT_EQ(bounds, cv::Rect(30, 30, 120, 100));
  EXPECT_GT(part.second_area, 0.0);
}

TEST(ContourMethod, RefusesNoPartEdgeAndAmbiguous) {
  cv::Mat empty(200, 200, CV_8UC1, cv::Scalar(0));
  EXPECT_EQ(kind_of([&] { choose_part(empty); }), VisionErrorKind::kNoPart);
  cv::Mat cut = empty.clone();
  cv::rectangle(cut, cv::Rect(-20, 40, 120, 100), cv::Scalar(255), 1);
  EXPECT_EQ(kind_of([&] { choose_part(cut); }), VisionErrorKind::kPartTouchesEdge);
  cv::Mat two = empty.clone();
  cv::rectangle(two, cv::Rect(10, 50, 80, 80), cv::Scalar(255), 1);
  cv::rectangle(two, cv::Rect(110, 50, 75, 80), cv::Scalar(255), 1);
  EXPECT_EQ(kind_of([&] { choose_part(two); }), VisionErrorKind::kAmbiguousParts);
}

TEST(ContourMethod, RefinementFindsTheSubPixelEdge) {
  // A bright disc with anti-aliased edge, radius 60.3 px, centre (100.4, 99.7).
  // Rendered 8x supersampled without anti-aliasing then area-averaged: exact pixel coverage.
  cv::Mat fine(1600, 1600, CV_8UC1, cv::Scalar(30));
  cv::Mat image;
  std::vector<cv::Point> disc;
  for (int k = 0; k < 1440; ++k) {
    const double a = k * CV_PI / 720;
    disc.emplace_back(static_cast<int>(std::lround(((100.4 + 60.3 * std::cos(a)) * 8 + 3.5) * 256)),
                      static_cast<int>(std::lround(((99.7 + 60.3 * std::sin(a)) * 8 + 3.5) * 256)));
  }
  cv::fillPoly(fine, std::vector<std::vector<cv::Point>>{disc}, cv::Scalar(180), cv::LINE_8, 8);
  cv::resize(fine, image, cv::Size(200, 200), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(image, image, cv::Size(), 0.7);
  const EdgeMap edges = detect_edges(image);
  PartRules rules;
  rules.grown_by = 1;
  const PartOutline part = choose_part(close_edge_gaps(edges.edges, 1), rules);
  ASSERT_TRUE(part.closed);
  const std::vector<cv::Point2d> refined = refine_outline(image, part.contour, 1);
  ASSERT_GE(refined.size(), part.contour.size() / 2);
  double worst = 0.0;
  double mean = 0.0;
  double mean_raw = 0.0;
  for (const cv::Point2d& p : refined) {
    const double error = std::abs(std::hypot(p.x - 100.4, p.y - 99.7) - 60.3);
    worst = std::max(worst, error);
    mean += error / static_cast<double>(refined.size());
  }
  for (const cv::Point& p : part.contour) {
    mean_raw += std::abs(std::hypot(p.x - 100.4, p.y - 99.7) - 60.3) / static_cast<double>(part.contour.size());
  }
  std::printf("refinement: mean %.3f px, worst %.3f px (coarse contour: mean %.3f px)\n", mean, worst, mean_raw);
  EXPECT_LT(mean, 0.1);  // the mid-level iso-contour of an area-sampled disc
  EXPECT_LT(mean, mean_raw / 3);
  EXPECT_LT(worst, 0.25);
}

TEST(ContourMethod, RefinementIgnoresALightingGradient) {
  // A bright square (edges at x = 40.3 and 159.6, y = 30.2 and 129.7) on a dark background, the
  // whole image lit from the left: 100 % at the left edge, 45 % at the right. The midway level is
  // local, so neither side moves.
  cv::Mat fine(1600, 1600, CV_32F, cv::Scalar(25));
  cv::rectangle(fine, cv::Point(static_cast<int>(40.3 * 8 + 3.5 + 0.5), static_cast<int>(30.2 * 8 + 3.5 + 0.5)),
                cv::Point(static_cast<int>(159.6 * 8 + 3.5 - 0.5), static_cast<int>(129.7 * 8 + 3.5 - 0.5)), cv::Scalar(190), cv::FILLED);
  for (int x = 0; x < fine.cols; ++x) fine.col(x) *= 1.0 - 0.55 * x / fine.cols;
  cv::Mat image;
  cv::resize(fine, image, cv::Size(200, 200), 0, 0, cv::INTER_AREA);
  cv::GaussianBlur(image, image, cv::Size(), 0.7);
  image.convertTo(image, CV_8U);
  const EdgeMap edges = detect_edges(image);
  PartRules rules;
  rules.grown_by = 1;
  const PartOutline part = choose_part(close_edge_gaps(edges.edges, 1), rules);
  ASSERT_TRUE(part.closed);
  const std::vector<cv::Point2d> refined = refine_outline(image, part.contour, 1);
  double worst = 0.0;
  for (const cv::Point2d& p : refined) {
    if (p.y > 40 && p.y < 120) worst = std::max(worst, std::min(std::abs(p.x - 40.3), std::abs(p.x - 159.6)));
    if (p.x > 50 && p.x < 150) worst = std::max(worst, std::min(std::abs(p.y - 30.2), std::abs(p.y - 129.7)));
  }
  EXPECT_LT(worst, 0.15) << "px";
}

TEST(ContourMethod, CornerRestorationSharpensPolygonCorners) {
  std::vector<cv::Point2d> rounded;
  // A 40 x 30 rectangle whose corners were rounded with radius 2 (as smoothing does).
  auto arc = [&](double cx, double cy, double a0) {
    for (int k = 0; k <= 3; ++k) {
      const double a = (a0 + 30.0 * k) * CV_PI / 180.0;
      rounded.emplace_back(cx + 2 * std::cos(a), cy + 2 * std::sin(a));
    }
  };
  for (int x = 2; x < 38; ++x) rounded.emplace_back(x, 0);
  arc(38, 2, 270);
  for (int y = 3; y < 28; ++y) rounded.emplace_back(40, y);
  arc(38, 28, 0);
  for (int x = 37; x > 2; --x) rounded.emplace_back(x, 30);
  arc(2, 28, 90);
  for (int y = 27; y > 2; --y) rounded.emplace_back(0, y);
  arc(2, 2, 180);
  restore_corners(rounded, 1.0);
  for (const cv::Point2d corner : {cv::Point2d(40, 0), cv::Point2d(40, 30), cv::Point2d(0, 30), cv::Point2d(0, 0)}) {
    double best = 1e9;
    for (const cv::Point2d& p : rounded) best = std::min(best, std::hypot(p.x - corner.x, p.y - corner.y));
    EXPECT_LT(best, 0.2) << corner;
  }
}

// A rectangle with corners of radius r, a point every px (an outline from refine_outline at scale 1).
std::vector<cv::Point2d> rounded_rectangle(double w, double h, double r) {
  std::vector<cv::Point2d> out;
  auto side = [&](cv::Point2d a, cv::Point2d b) {
    const int n = static_cast<int>(std::lround(std::hypot(b.x - a.x, b.y - a.y)));
    for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  };
  auto arc = [&](cv::Point2d c, double a0) {
    const int n = std::max(2, static_cast<int>(std::lround(r * CV_PI / 2)));
    for (int i = 0; i < n; ++i) {
      const double a = (a0 + 90.0 * i / n) * CV_PI / 180.0;
      out.emplace_back(c.x + r * std::cos(a), c.y + r * std::sin(a));
    }
  };
  side({r, 0}, {w - r, 0});
  arc({w - r, r}, 270);
  side({w, r}, {w, h - r});
  arc({w - r, h - r}, 0);
  side({w - r, h}, {r, h});
  arc({r, h - r}, 90);
  side({0, h - r}, {0, r});
  arc({r, r}, 180);
  return out;
}

double nearest(const std::vector<cv::Point2d>& outline, cv::Point2d p) {
  double best = 1e9;
  for (const cv::Point2d& q : outline) best = std::min(best, std::hypot(p.x - q.x, p.y - q.y));
  return best;
}

TEST(ContourMethod, CornerRestorationKeepsRealRounds) {
  // Radius 3.5 px: the outline passes the corner by 1.45 px, more than a focused lens's blur cuts
  // (about 0.5-1 px), so it is the part's own round (a cast fillet) and must stay round.
  std::vector<cv::Point2d> outline = rounded_rectangle(60, 40, 3.5);
  restore_corners(outline, 1.0);
  for (const cv::Point2d corner : {cv::Point2d(60, 0), cv::Point2d(60, 40), cv::Point2d(0, 40), cv::Point2d(0, 0)}) {
    EXPECT_GT(nearest(outline, corner), 1.3) << corner << " was sharpened";
  }
  // The same outline with a limit for a very blurry photo (2.5 px) is sharpened.
  std::vector<cv::Point2d> blurry = rounded_rectangle(60, 40, 3.5);
  restore_corners(blurry, 1.0, 2.5);
  EXPECT_LT(nearest(blurry, {60, 40}), 0.3);
}

TEST(ContourMethod, EdgeBlurMeasuresTheLensSigma) {
  for (const double sigma : {0.7, 1.2, 2.0}) {
    // A 120 x 80 px bright square, area-sampled from 8x finer, blurred with the given sigma.
    cv::Mat fine(200 * 8, 200 * 8, CV_32F, cv::Scalar(40));
    cv::rectangle(fine, cv::Rect(40 * 8, 60 * 8, 120 * 8, 80 * 8), cv::Scalar(200), cv::FILLED);
    cv::Mat image;
    cv::resize(fine, image, cv::Size(200, 200), 0, 0, cv::INTER_AREA);
    cv::GaussianBlur(image, image, cv::Size(), sigma, sigma);
    image.convertTo(image, CV_8U);
    std::vector<cv::Point2d> outline;
    for (int x = 40; x < 160; ++x) outline.emplace_back(x, 59.5);
    for (int y = 60; y < 140; ++y) outline.emplace_back(159.5, y);
    for (int x = 160; x > 40; --x) outline.emplace_back(x, 139.5);
    for (int y = 140; y > 60; --y) outline.emplace_back(39.5, y);
    const double measured = edge_blur_px(image, outline);
    std::printf("edge blur: sigma %.2f -> measured %.3f px\n", sigma, measured);
    // The pixel's own area and the bilinear profile add about 0.3 px (in quadrature) at small sigma.
    EXPECT_NEAR(measured, std::sqrt(sigma * sigma + 0.3 * 0.3), 0.2) << sigma;
  }
}

// ---- Stage 5: field frame ----

TEST(FieldFrame, PaperScaleAndAspectCheck) {
  const FieldFrame frame = field_frame_for({320, 240}, {400, 300});
  EXPECT_DOUBLE_EQ(frame.mm_per_px, 1.25);
  EXPECT_EQ(frame.to_mm({14, 70}), cv::Point2d(17.5, -87.5));
  EXPECT_EQ(frame.to_px({17.5, -87.5}), cv::Point2d(14, 70));
  EXPECT_DOUBLE_EQ(field_frame_for({4000, 3000}, {400, 300}).mm_per_px, 0.1);
  EXPECT_EQ(kind_of([] { field_frame_for({512, 512}, {400, 300}); }), VisionErrorKind::kBadOption);
  EXPECT_EQ(kind_of([] { field_frame_for({320, 240}, {0, 300}); }), VisionErrorKind::kBadOption);
}

// ---- Stage 6/7: lattice and codes ----

TEST(Lattice, SquareOnTheLatticeGivesItsOwnCorners) {
  const std::vector<cv::Point2d> square = {{0, 0}, {5, 0}, {5, -5}, {0, -5}};  // mm, step 1.25 -> 4 x 4 cells
  const std::vector<LatticePoint> ring = orient_from_leftmost(resample_onto_lattice(square, 1.25), PathDirection::kClockwise);
  ASSERT_EQ(ring.size(), 16u);
  EXPECT_EQ(ring.front(), LatticePoint(0, -4));  // lowest of the left-most: goes up first
  const std::vector<DirectionCode> codes = codes_for_ring(ring);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(codes[static_cast<size_t>(i)], DirectionCode::kNorth);
  for (int i = 4; i < 8; ++i) EXPECT_EQ(codes[static_cast<size_t>(i)], DirectionCode::kEast);
  EXPECT_EQ(integrate_codes(ring.front(), codes).back(), ring.front());
}

TEST(Lattice, CircleIsEightConnectedCloseAndWithinHalfAStep) {
  for (const double step : {1.25, 0.5, 2.0}) {
    std::vector<cv::Point2d> circle;
    for (int k = 0; k < 720; ++k) circle.emplace_back(100 + 37.3 * std::cos(k * CV_PI / 360), -80 + 37.3 * std::sin(k * CV_PI / 360));
    const std::vector<LatticePoint> ring = resample_onto_lattice(circle, step);
    ASSERT_GT(ring.size(), 10u);
    const std::vector<DirectionCode> codes = codes_for_ring(ring);  // throws unless 8-connected
    for (const LatticePoint& p : ring) {
      const double r = std::hypot(p.x * step - 100, p.y * step + 80);
      EXPECT_LE(std::abs(r - 37.3), step * 0.5 + 1e-9);
    }
    for (const DirectionCode code : codes) EXPECT_NE(code, DirectionCode::kStop);
  }
}

TEST(Lattice, RetracedSpikesAreRemoved) {
  std::vector<LatticePoint> ring = {{0, 0}, {1, 0}, {2, 0}, {3, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}, {0, 0}};
  remove_retraced_steps(ring);
  const std::vector<LatticePoint> expected = {{0, 0}, {1, 0}, {2, 0}, {2, 1}, {1, 1}, {0, 1}};
  EXPECT_EQ(ring, expected);
}

TEST(Lattice, CounterClockwiseStartsAtTheHighestLeftmostAndGoesDown) {
  const std::vector<cv::Point2d> square = {{0, 0}, {5, 0}, {5, -5}, {0, -5}};
  const std::vector<LatticePoint> ring = orient_from_leftmost(resample_onto_lattice(square, 1.25), PathDirection::kCounterClockwise);
  EXPECT_EQ(ring.front(), LatticePoint(0, 0));
  EXPECT_EQ(codes_for_ring(ring).front(), DirectionCode::kSouth);
  EXPECT_GT(signed_area2(ring), 0);
}

TEST(Lattice, CodesRefuseGapsAndRepeats) {
  EXPECT_THROW(codes_for_ring({{0, 0}, {2, 0}, {1, 1}}), std::invalid_argument);
  EXPECT_THROW(codes_for_ring({{0, 0}, {0, 0}, {1, 1}}), std::invalid_argument);
}

// ---- Stage 8: inset ----

TEST(Inset, RectangleShrinksByTheInsetOnEverySide) {
  const std::vector<cv::Point2d> rect = {{100, -100}, {200, -100}, {200, -160}, {100, -160}};
  const std::vector<cv::Point2d> inner = inset_outline(rect, 5.0, 0.1);
  const std::vector<cv::Point2d> expected = {{105, -105}, {195, -105}, {195, -155}, {105, -155}};
  EXPECT_LT(scene::hausdorff_mm(inner, expected), 0.15);
  EXPECT_EQ(kind_of([&] { inset_outline(rect, 31.0, 0.2); }), VisionErrorKind::kBadOption);
  EXPECT_EQ(inset_outline(rect, 0.0, 0.1), rect);
}

TEST(Inset, ConcaveCornerBecomesAnArc) {
  const std::vector<cv::Point2d> l = scene::part_outline_mm(scene::PartKind::kLBracket, {200, -150}, 0);
  const std::vector<cv::Point2d> inner = inset_outline(l, 10.0, 0.1);
  // The inner corner of the L is at (160, -170); the inset path keeps 10 mm from it.
  double nearest = 1e9;
  for (const cv::Point2d& p : inner) nearest = std::min(nearest, std::hypot(p.x - 160, p.y + 170));
  EXPECT_NEAR(nearest, 10.0, 0.15);
}

// ---- The whole pipeline: options ----

TEST(Pipeline, AbsurdOptionsAreBadOptions) {
  const cv::Mat grey(240, 320, CV_8UC1, cv::Scalar(0));
  auto with = [&](auto tweak) {
    SealpathOptions o;
    tweak(o);
    return kind_of([&] { run_sealpath(grey, o); });
  };
  EXPECT_EQ(with([](SealpathOptions& o) { o.step_mm = 0; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.step_mm = -1; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.step_mm = NAN; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.inset_mm = -2; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.inset_mm = 200; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.field = {1e9, 1e9}; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions& o) { o.canny = CannyThresholds{50, 10}; }), VisionErrorKind::kBadOption);
  EXPECT_EQ(with([](SealpathOptions&) {}), VisionErrorKind::kNoPart);
}

TEST(Pipeline, InsetPathKeepsItsDistanceFromTheTrueOutline) {
  scene::SceneOptions so;
  so.part = scene::PartKind::kChamferedCover;
  so.size = {1600, 1200};
  const scene::Scene s = scene::render_scene(so);
  SealpathOptions o;
  o.inset_mm = 6.0;
  const SealpathResult r = run_sealpath(to_gray8(s.image), o);
  std::vector<cv::Point2d> path;
  for (const LatticePoint& p : r.lattice) path.push_back(cv::Point2d(p) * r.step_mm);
  EXPECT_LT(scene::hausdorff_mm(path, inset_outline(s.outline_mm, 6.0, 0.05)), 1.15);
}

TEST(Pipeline, StepAndResolutionAreIndependent) {
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(1600, 1200)}) {
    scene::SceneOptions so;
    so.part = scene::PartKind::kRoundedRectangle;
    so.size = size;
    const scene::Scene s = scene::render_scene(so);
    for (const double step : {1.25, 2.5}) {
      SealpathOptions o;
      o.step_mm = step;
      const SealpathResult r = run_sealpath(to_gray8(s.image), o);
      // Perimeter of the 240 x 160 rectangle with 20 mm corners: 2 * (200 + 120) + 2 pi 20 = 765.7 mm.
      EXPECT_NEAR(r.length_mm, 765.7, 0.09 * 765.7) << size << " step " << step;
      EXPECT_NEAR(static_cast<double>(r.codes.size()) * step, 700, 120);
    }
  }
}

}  // namespace
}  // namespace autoseal::vision
