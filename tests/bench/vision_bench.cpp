// vision_bench: (a) cv::imread + cv::Canny alone and (b) the whole sealpath pipeline (load, every
// stage, codes; no overlay) on the same 320x240 and 4000x3000 photos, then the ratio b / a.
// Targets (issue 3): b / a <= 1.5 at 4000x3000, b < 5 ms at 320x240.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "autoseal/vision/photo.h"
#include "autoseal/vision/pipeline.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;

std::string photo_path(cv::Size size) {
  static std::map<int, std::string> paths;
  auto found = paths.find(size.width);
  if (found != paths.end()) return found->second;
  const fs::path dir = fs::temp_directory_path() / ("vision_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  autoseal::scene::SceneOptions o;
  o.size = size;
  o.part = autoseal::scene::PartKind::kEngineBlock;
  o.stray_washer = true;
  o.noise_sigma = 2.5;
  const std::string path = (dir / ("engine_" + std::to_string(size.width) + ".jpg")).string();
  cv::imwrite(path, autoseal::scene::render_scene(o).image, {cv::IMWRITE_JPEG_QUALITY, 90});
  paths[size.width] = path;
  return path;
}

void imread_canny(benchmark::State& state, cv::Size size) {
  const std::string path = photo_path(size);
  for (auto _ : state) {
    const cv::Mat grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
    cv::Mat edges;
    cv::Canny(grey, edges, 50, 150);
    benchmark::DoNotOptimize(edges.data);
  }
}

void sealpath_pipeline(benchmark::State& state, cv::Size size) {
  const std::string path = photo_path(size);
  autoseal::vision::SealpathOptions options;
  options.field = {400.0, 400.0 * size.height / size.width};
  size_t codes = 0;
  for (auto _ : state) {
    const autoseal::vision::SealpathResult result = autoseal::vision::run_sealpath(autoseal::vision::load_grayscale(path), options);
    codes = result.codes.size();
    benchmark::DoNotOptimize(result.codes.data());
  }
  state.counters["codes"] = static_cast<double>(codes);
}

// Keeps the real time per iteration of each run, to print b / a at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration && run.iterations > 0) {
        std::string name = run.benchmark_name();
        const size_t suffix = name.find("/real_time");
        if (suffix != std::string::npos) name.erase(suffix);
        ms_[name] = run.real_accumulated_time / static_cast<double>(run.iterations) * 1e3;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    for (const char* size : {"320x240", "4000x3000"}) {
      const auto a = ms_.find(std::string("imread_canny/") + size);
      const auto b = ms_.find(std::string("sealpath_pipeline/") + size);
      if (a == ms_.end() || b == ms_.end()) continue;
      std::printf("%-9s  a = imread+Canny %8.2f ms   b = sealpath %8.2f ms   b/a = %.2f\n", size, a->second, b->second,
                  b->second / a->second);
    }
    std::printf("targets: b/a <= 1.5 at 4000x3000, b < 5 ms at 320x240\n");
  }

 private:
  std::map<std::string, double> ms_;
};

}  // namespace

int main(int argc, char** argv) {
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(4000, 3000)}) {
    const std::string name = std::to_string(size.width) + "x" + std::to_string(size.height);
    benchmark::RegisterBenchmark(("imread_canny/" + name).c_str(), imread_canny, size)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("sealpath_pipeline/" + name).c_str(), sealpath_pipeline, size)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(fs::temp_directory_path() / ("vision_bench_" + std::to_string(::getpid())), ec);
  return 0;
}
