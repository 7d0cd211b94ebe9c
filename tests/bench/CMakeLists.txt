# tests/bench/: vision_bench times cv::imread + cv::Canny against the whole sealpath pipeline on a
# 320x240 and a 4000x3000 photo and prints the ratio. Not a timing test: CTest only runs it once, on
# the small photo, to prove it works.
find_package(benchmark REQUIRED)
add_executable(vision_bench vision_bench.cpp)
target_link_libraries(vision_bench PRIVATE autoseal_vision autoseal_test_scene benchmark::benchmark)
autoseal_warnings(vision_bench)
add_test(NAME vision_bench_smoke COMMAND vision_bench --benchmark_filter=320x240 --benchmark_min_time=0.001)

# registration_bench: sealpath with registration (issue 11) on renders through known cameras: the
# per-scene accuracy table (true and calibrated camera models) and imread + Canny vs the registered
# chain on a 4000x3000 JPEG. Run by hand (the whole table renders for minutes).
add_executable(registration_bench registration_bench.cpp)
target_link_libraries(registration_bench PRIVATE autoseal_registration autoseal_vision autoseal_test_scene)
autoseal_warnings(registration_bench)
# CTest runs one webcam scene with the true camera model (fails if it is over 1.3 mm or does not run).
add_test(NAME registration_bench_smoke COMMAND registration_bench --accuracy --no-calibrated --only "webcam above, tilted 5")
