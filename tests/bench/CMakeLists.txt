# tests/bench/: vision_bench times cv::imread + cv::Canny against the whole sealpath pipeline on a
# 320x240 and a 4000x3000 photo and prints the ratio. Not a timing test: CTest only runs it once, on
# the small photo, to prove it works.
find_package(benchmark REQUIRED)
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE autoseal_vision autoseal_test_scene benchmark::benchmark)
autoseal_warnings(vision_bench)
add_test(NAME vision_bench_smoke COMMAND vision_bench --benchmark_filter=320x240 --benchmark_min_time=0.001)
