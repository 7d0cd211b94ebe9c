// `sealcal mat` and `sealcal board`, run as the user runs them: the PNG's pHYs and pixel size give
// the true size, the PDF's pages are the true size (whole, or A4/A3 tiles), the printed markers and
// chessboard are found where they should be (in the PDFs too, rendered back by poppler: the tiles
// put together are the mat), and bad input exits 2 (a failed write 7), leaving nothing.
#include <gtest/gtest.h>

#include "autoseal/testing/program_dir.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <poppler/cpp/poppler-document.h>
#include <poppler/cpp/poppler-page-renderer.h>
#include <poppler/cpp/poppler-page.h>
#include <zlib.h>

#include "autoseal/registration/field_mat.h"
#include "autoseal/registration/field_mat_drawing.h"
#include "mat_markers_check.h"

namespace {

namespace fs = std::filesystem;
namespace reg = autoseal::registration;

class SealcalPrint : public ::testing::Test {
 protected:
  int run(const std::string& args) { return folder_.run(SEALCAL_EXE, args); }
  std::string read(const std::string& name) { return folder_.read(name); }
  std::string p(const std::string& name) { return (dir_ / name).string(); }
  // Nothing but the captured stdout/stderr in the directory: no output, no temporary file.
  bool only_logs() {
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (name != "stdout" && name != "stderr") return false;
    }
    return true;
  }

  autoseal::testing::ProgramDir folder_{"sealcal_print"};
  fs::path dir_ = folder_.path();
};

uint32_t be32(const std::string& s, size_t at) {
  return (uint32_t{static_cast<unsigned char>(s[at])} << 24) | (uint32_t{static_cast<unsigned char>(s[at + 1])} << 16) |
         (uint32_t{static_cast<unsigned char>(s[at + 2])} << 8) | uint32_t{static_cast<unsigned char>(s[at + 3])};
}

// The PNG's pHYs chunk as dots per inch (x, y), its CRC checked; -1 if there is none or it is bad.
struct Phys {
  double dpi_x = -1, dpi_y = -1;
  int unit = -1;
};
Phys read_phys(const std::string& png) {
  Phys phys;
  if (png.size() < 8 || png.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return phys;
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t length = be32(png, at);
    const std::string type = png.substr(at + 4, 4);
    if (at + 12 + length > png.size()) break;
    if (type == "pHYs" && length == 9) {
      const auto* bytes = reinterpret_cast<const Bytef*>(png.data() + at + 4);
      const uLong crc = crc32(crc32(0L, Z_NULL, 0), bytes, 4 + length);
      if (crc != be32(png, at + 8 + length)) return phys;
      phys.unit = static_cast<unsigned char>(png[at + 16]);
      phys.dpi_x = be32(png, at + 8) * 0.0254;
      phys.dpi_y = be32(png, at + 12) * 0.0254;
      return phys;
    }
    if (type == "IDAT") break;  // pHYs must come before the image data
    at += 12 + length;
  }
  return phys;
}

struct PdfPages {
  int count = -1;                            // the page tree's /Count
  int page_objects = 0;                      // /Type /Page objects
  std::vector<std::pair<double, double>> media_boxes;  // width, height in points
};
PdfPages read_pdf_pages(const std::string& pdf) {
  PdfPages pages;
  EXPECT_EQ(pdf.compare(0, 5, "%PDF-"), 0);
  const std::regex media(R"(/MediaBox\s*\[\s*([-0-9.]+)\s+([-0-9.]+)\s+([-0-9.]+)\s+([-0-9.]+)\s*\])");
  for (auto it = std::sregex_iterator(pdf.begin(), pdf.end(), media); it != std::sregex_iterator(); ++it) {
    pages.media_boxes.emplace_back(std::stod((*it)[3]) - std::stod((*it)[1]), std::stod((*it)[4]) - std::stod((*it)[2]));
  }
  const std::regex page(R"(/Type\s*/Page\b[^s])");
  pages.page_objects = static_cast<int>(std::distance(std::sregex_iterator(pdf.begin(), pdf.end(), page), std::sregex_iterator()));
  std::smatch count;
  if (std::regex_search(pdf, count, std::regex(R"(/Type\s*/Pages\s*/Kids\s*\[[^\]]*\]\s*/Count\s+(\d+))")) ||
      std::regex_search(pdf, count, std::regex(R"(/Count\s+(\d+))"))) {
    pages.count = std::stoi(count[1]);
  }
  return pages;
}

constexpr double kPtPerMm = 72.0 / 25.4;
// pHYs holds whole pixels per metre: the DPI read back is the asked one within half a step.
constexpr double kPhysDpiTolerance = 0.0254 / 2 + 1e-9;

TEST_F(SealcalPrint, MatPngAtDefaultDpiCarriesItAndMeasures500By400Mm) {
  ASSERT_EQ(run("mat -o " + p("mat.png")), 0) << read("stderr");
  const std::string png = read("mat.png");
  const Phys phys = read_phys(png);
  EXPECT_EQ(phys.unit, 1);  // metres
  EXPECT_NEAR(phys.dpi_x, 300.0, kPhysDpiTolerance);
  EXPECT_NEAR(phys.dpi_y, 300.0, kPhysDpiTolerance);
  const cv::Mat image = cv::imread(p("mat.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.type(), CV_8UC1);
  EXPECT_NEAR(image.cols, 500 / 25.4 * phys.dpi_x, 1.0);
  EXPECT_NEAR(image.rows, 400 / 25.4 * phys.dpi_y, 1.0);
}

TEST_F(SealcalPrint, MatPngAt150DpiHasTheMarkersWhereFieldMatPutsThem) {
  ASSERT_EQ(run("mat -o " + p("mat.png") + " --dpi 150"), 0) << read("stderr");
  const Phys phys = read_phys(read("mat.png"));
  ASSERT_NEAR(phys.dpi_x, 150.0, kPhysDpiTolerance);
  const cv::Mat image = cv::imread(p("mat.png"), cv::IMREAD_GRAYSCALE);
  const double px_per_mm = phys.dpi_x / 25.4;
  EXPECT_NEAR(image.cols, 500 * px_per_mm, 1.0);
  EXPECT_NEAR(image.rows, 400 * px_per_mm, 1.0);

  reg::testing::expect_mat_markers_where_drawn(image, px_per_mm, "mat.png");
  // The field's border, 400 mm long: its light line crosses the middle row at x = 0 and x = 400 mm.
  const int row = static_cast<int>(std::lround(reg::field_to_mat_pixel({200, -150}, px_per_mm).y));
  std::vector<int> light;
  for (int c = 0; c < image.cols; ++c) {
    if (image.at<unsigned char>(row, c) > 100) light.push_back(c);
  }
  ASSERT_FALSE(light.empty());
  EXPECT_NEAR((light.back() - light.front()) / px_per_mm, 400.0, 1.0);
}

TEST_F(SealcalPrint, MatPdfIsOnePageOf500By400Mm) {
  ASSERT_EQ(run("mat -o " + p("mat.pdf")), 0) << read("stderr");
  const PdfPages pages = read_pdf_pages(read("mat.pdf"));
  EXPECT_EQ(pages.count, 1);
  EXPECT_EQ(pages.page_objects, 1);
  ASSERT_EQ(pages.media_boxes.size(), 1u);
  EXPECT_NEAR(pages.media_boxes[0].first, 1417.3, 0.05);
  EXPECT_NEAR(pages.media_boxes[0].second, 1133.9, 0.05);
}

void expect_pages(const PdfPages& pages, int count, double short_mm, double long_mm) {
  EXPECT_EQ(pages.count, count);
  EXPECT_EQ(pages.page_objects, count);
  ASSERT_EQ(static_cast<int>(pages.media_boxes.size()), count);
  for (const auto& [w, h] : pages.media_boxes) {
    EXPECT_NEAR(std::min(w, h), short_mm * kPtPerMm, 0.05);
    EXPECT_NEAR(std::max(w, h), long_mm * kPtPerMm, 0.05);
  }
}

// A4 (190 x 277 mm printed per page, 10 mm overlap at least): 3 x 2 portrait or 2 x 3 landscape.
TEST_F(SealcalPrint, MatTiledOnA4IsSixA4Pages) {
  ASSERT_EQ(run("mat -o " + p("a4.pdf") + " --tile a4"), 0) << read("stderr");
  expect_pages(read_pdf_pages(read("a4.pdf")), 6, 210, 297);
  EXPECT_NE(read("stdout").find("6 A4"), std::string::npos) << read("stdout");
}

// A3 portrait prints 277 x 400 mm a page: two pages side by side hold the 500 x 400 mm mat.
TEST_F(SealcalPrint, MatTiledOnA3IsTwoA3Pages) {
  ASSERT_EQ(run("mat -o " + p("a3.pdf") + " --tile A3"), 0) << read("stderr");
  expect_pages(read_pdf_pages(read("a3.pdf")), 2, 297, 420);
}

// The chessboard's inner corners, found by OpenCV, 25 mm apart at the PNG's DPI.
void expect_board(const cv::Mat& image, double px_per_mm, int cols, int rows, double square_mm) {
  std::vector<cv::Point2f> corners;
  ASSERT_TRUE(cv::findChessboardCornersSB(image, cv::Size(cols, rows), corners));
  ASSERT_EQ(static_cast<int>(corners.size()), cols * rows);
  double worst = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const double d = cv::norm(corners[static_cast<size_t>(r * cols + c + 1)] - corners[static_cast<size_t>(r * cols + c)]);
      worst = std::max(worst, std::abs(d / px_per_mm - square_mm));
    }
  }
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double d = cv::norm(corners[static_cast<size_t>((r + 1) * cols + c)] - corners[static_cast<size_t>(r * cols + c)]);
      worst = std::max(worst, std::abs(d / px_per_mm - square_mm));
    }
  }
  EXPECT_LT(worst, 0.1) << "mm, worst square side error";
}

TEST_F(SealcalPrint, BoardPngIsA9By6ChessboardOf25MmSquares) {
  ASSERT_EQ(run("board -o " + p("board.png") + " --dpi 100"), 0) << read("stderr");
  const Phys phys = read_phys(read("board.png"));
  ASSERT_NEAR(phys.dpi_x, 100.0, kPhysDpiTolerance);
  const cv::Mat image = cv::imread(p("board.png"), cv::IMREAD_GRAYSCALE);
  const double px_per_mm = phys.dpi_x / 25.4;
  // 10 x 7 squares and a 12.5 mm margin on each side.
  EXPECT_NEAR(image.cols, 275 * px_per_mm, 1.0);
  EXPECT_NEAR(image.rows, 200 * px_per_mm, 1.0);
  expect_board(image, px_per_mm, 9, 6, 25.0);
}

TEST_F(SealcalPrint, BoardPngOtherSizeByOptions) {
  ASSERT_EQ(run("board -o " + p("board.png") + " --dpi 100 --cols 7 --rows 5 --square 30"), 0) << read("stderr");
  const cv::Mat image = cv::imread(p("board.png"), cv::IMREAD_GRAYSCALE);
  expect_board(image, read_phys(read("board.png")).dpi_x / 25.4, 7, 5, 30.0);
}

TEST_F(SealcalPrint, BoardPdfIsOnePageOfTheBoardAndMargin) {
  ASSERT_EQ(run("board -o " + p("board.pdf")), 0) << read("stderr");
  const PdfPages pages = read_pdf_pages(read("board.pdf"));
  ASSERT_EQ(pages.media_boxes.size(), 1u);
  EXPECT_NEAR(pages.media_boxes[0].first, 275 * kPtPerMm, 0.05);
  EXPECT_NEAR(pages.media_boxes[0].second, 200 * kPtPerMm, 0.05);
}

TEST_F(SealcalPrint, BadInputExits2AndWritesNothing) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mat -o " + p("mat.jpg"), ".png or .pdf"},
      {"mat -o " + p("mat"), ".png or .pdf"},
      {"mat -o " + p("mat.png") + " --dpi 10", "dpi"},
      {"mat -o " + p("mat.png") + " --dpi 601", "dpi"},
      {"mat -o " + p("mat.png") + " --dpi abc", "dpi"},
      {"mat -o " + p("mat.pdf") + " --dpi 300", "--dpi is for PNG"},
      {"mat -o " + p("mat.png") + " --tile a4", "--tile makes a PDF"},
      {"mat -o " + p("mat.pdf") + " --tile a5", "tile"},
      {"mat", "output"},
      {"board -o " + p("board.png") + " --cols 2", "cols"},
      {"board -o " + p("board.png") + " --rows 31", "rows"},
      {"board -o " + p("board.png") + " --square 0", "square"},
      {"board -o " + p("board.png") + " --square 101", "square"},
      {"board -o " + p("board.png") + " --cols 20 --square 60", "at most 1000 mm"},
      {"board -o " + p("board.svg"), ".png or .pdf"},
      {"board -o " + p("board.pdf") + " --dpi 200", "--dpi is for PNG"},
  };
  for (const auto& [args, fragment] : cases) {
    EXPECT_EQ(run(args), 2) << args;
    const std::string err = read("stderr");
    EXPECT_NE(err.find(fragment), std::string::npos) << args << "\n" << err;
    EXPECT_TRUE(only_logs()) << args;
  }
}

TEST_F(SealcalPrint, HelpDocumentsTheExitCodes) {
  for (const char* command : {"mat", "board"}) {
    EXPECT_EQ(run(std::string(command) + " --help"), 0);
    const std::string out = read("stdout");
    for (const char* line : {"0  written", "2  usage", "7  cannot write"}) {
      EXPECT_NE(out.find(line), std::string::npos) << command << ": " << line;
    }
  }
}

TEST_F(SealcalPrint, UnwritableOutputExits7AndLeavesNothing) {
  EXPECT_EQ(run("mat -o " + p("no/such/dir/mat.png")), 7);
  EXPECT_NE(read("stderr").find("no/such/dir/mat.png"), std::string::npos) << read("stderr");
  EXPECT_EQ(read("stdout"), "");  // no "written" line for a file that was not
  fs::create_directories(dir_ / "taken.pdf");  // a directory where the file should go
  EXPECT_EQ(run("mat -o " + p("taken.pdf")), 7);
  EXPECT_NE(read("stderr").find("directory"), std::string::npos) << read("stderr");
  fs::remove(dir_ / "taken.pdf");
  EXPECT_TRUE(only_logs());
}

// An earlier good file stays whole when a later write fails (atomic replace, no partial file).
TEST_F(SealcalPrint, RefusedRunLeavesTheEarlierFileAsItWas) {
  ASSERT_EQ(run("mat -o " + p("mat.pdf")), 0);
  const std::string before = read("mat.pdf");
  EXPECT_EQ(run("mat -o " + p("mat.pdf") + " --tile a5"), 2);
  EXPECT_EQ(read("mat.pdf"), before);
}

// A PDF page rendered back (poppler) at `px_per_mm`, grey, and its MediaBox in points.
struct RenderedPage {
  cv::Mat image;
  double width_pt = 0, height_pt = 0;
};
std::vector<RenderedPage> render_pdf(const std::string& path, double px_per_mm) {
  std::vector<RenderedPage> pages;
  std::unique_ptr<poppler::document> doc(poppler::document::load_from_file(path));
  if (!doc) return pages;
  poppler::page_renderer renderer;
  renderer.set_render_hint(poppler::page_renderer::antialiasing, true);
  renderer.set_image_format(poppler::image::format_gray8);
  for (int i = 0; i < doc->pages(); ++i) {
    std::unique_ptr<poppler::page> page(doc->create_page(i));
    const poppler::rectf box = page->page_rect(poppler::media_box);
    poppler::image image = renderer.render_page(page.get(), px_per_mm * 25.4, px_per_mm * 25.4);
    EXPECT_EQ(image.format(), poppler::image::format_gray8);
    const cv::Mat view(image.height(), image.width(), CV_8UC1, image.data(), static_cast<size_t>(image.bytes_per_row()));
    pages.push_back({view.clone(), box.width(), box.height()});
  }
  return pages;
}

// How far a printed region is from the mat's drawing: the mean grey difference and the share of
// pixels off by more than a quarter of the range (edge pixels differ by the renderers' rounding).
void expect_same_picture(const cv::Mat& printed, const cv::Mat& drawn, const std::string& what) {
  ASSERT_EQ(printed.size(), drawn.size()) << what;
  cv::Mat diff;
  cv::absdiff(printed, drawn, diff);
  EXPECT_LT(cv::mean(diff)[0], 1.0) << what;
  EXPECT_LT(cv::countNonZero(diff > 64), static_cast<int>(diff.total() / 1000)) << what;
}

constexpr double kRenderPxPerMm = 4.0;

TEST_F(SealcalPrint, MatPdfRenderedBackIsTheMatWithItsMarkers) {
  ASSERT_EQ(run("mat -o " + p("mat.pdf")), 0) << read("stderr");
  const std::vector<RenderedPage> pages = render_pdf(p("mat.pdf"), kRenderPxPerMm);
  ASSERT_EQ(pages.size(), 1u);
  EXPECT_NEAR(pages[0].width_pt, 500 * kPtPerMm, 0.01);
  EXPECT_NEAR(pages[0].height_pt, 400 * kPtPerMm, 0.01);
  const cv::Mat drawn = reg::draw_field_mat(kRenderPxPerMm);
  ASSERT_GE(pages[0].image.cols, drawn.cols);
  ASSERT_GE(pages[0].image.rows, drawn.rows);
  const cv::Mat printed = pages[0].image(cv::Rect(0, 0, drawn.cols, drawn.rows));
  expect_same_picture(printed, drawn, "mat.pdf");

  reg::testing::expect_mat_markers_where_drawn(printed, kRenderPxPerMm, "mat.pdf");
}

// Each page prints the mat's region [x, x + w] x [y, y + h] (mat mm from its top-left corner) in its
// area 10 mm inside the paper's edges; the margins are blank but for the marks and the label.
void expect_tiles(const std::vector<RenderedPage>& pages, double w, double h, const std::vector<double>& xs,
                  const std::vector<double>& ys) {
  ASSERT_EQ(pages.size(), xs.size() * ys.size());
  const cv::Mat mat = reg::draw_field_mat(kRenderPxPerMm);
  const double s = kRenderPxPerMm;
  const cv::Rect area(static_cast<int>(10 * s), static_cast<int>(10 * s), static_cast<int>(w * s), static_cast<int>(h * s));
  size_t index = 0;
  for (size_t r = 0; r < ys.size(); ++r) {
    for (size_t c = 0; c < xs.size(); ++c, ++index) {
      const std::string what = "page r" + std::to_string(r + 1) + "c" + std::to_string(c + 1);
      const cv::Mat& page = pages[index].image;
      const cv::Rect region(static_cast<int>(xs[c] * s), static_cast<int>(ys[r] * s), area.width, area.height);
      expect_same_picture(page(area), mat(region), what);
      cv::Mat margin = page.clone();
      margin(area).setTo(255);
      EXPECT_GT(cv::mean(margin)[0], 250.0) << what << ": the margin is not blank";
      EXPECT_LT(cv::mean(margin)[0], 255.0) << what << ": no marks in the margin";
    }
  }
}

// A4 portrait: 190 x 277 mm printed a page; 3 columns at x = 0, 155, 310 (35 mm overlap) and 2 rows
// at y = 0, 123 (154 mm overlap) cover the 500 x 400 mm mat.
TEST_F(SealcalPrint, MatTiledOnA4PutTogetherIsTheMat) {
  ASSERT_EQ(run("mat -o " + p("a4.pdf") + " --tile a4"), 0) << read("stderr");
  const std::vector<RenderedPage> pages = render_pdf(p("a4.pdf"), kRenderPxPerMm);
  for (const RenderedPage& page : pages) {
    EXPECT_NEAR(page.width_pt, 210 * kPtPerMm, 0.01);
    EXPECT_NEAR(page.height_pt, 297 * kPtPerMm, 0.01);
  }
  expect_tiles(pages, 190, 277, {0, 155, 310}, {0, 123});
}

// A3 portrait: 277 x 400 mm printed a page, 2 columns at x = 0 and 223 (54 mm overlap).
TEST_F(SealcalPrint, MatTiledOnA3PutTogetherIsTheMat) {
  ASSERT_EQ(run("mat -o " + p("a3.pdf") + " --tile a3"), 0) << read("stderr");
  const std::vector<RenderedPage> pages = render_pdf(p("a3.pdf"), kRenderPxPerMm);
  expect_tiles(pages, 277, 400, {0, 223}, {0});
}

TEST_F(SealcalPrint, BoardPdfRenderedBackIsA9By6ChessboardOf25MmSquares) {
  ASSERT_EQ(run("board -o " + p("board.pdf")), 0) << read("stderr");
  const std::vector<RenderedPage> pages = render_pdf(p("board.pdf"), kRenderPxPerMm);
  ASSERT_EQ(pages.size(), 1u);
  expect_board(pages[0].image, kRenderPxPerMm, 9, 6, 25.0);
}

}  // namespace
