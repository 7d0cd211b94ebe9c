# tests/bench_sender/: bytes on the wire per code and underruns for a 10,000-code job (prints
# figures; run by hand: build/<preset>/tests/bench_sender/bench_sender [speed]).
if(TARGET sealsend AND TARGET sealsim)
  find_package(nlohmann_json REQUIRED)
  add_executable(bench_sender bench_sender.cpp)
  target_link_libraries(bench_sender PRIVATE autoseal_test_host nlohmann_json::nlohmann_json)
  target_compile_definitions(bench_sender PRIVATE
    SEALSEND_PATH="$<TARGET_FILE:sealsend>" SEALSIM_PATH="$<TARGET_FILE:sealsim>")
  add_dependencies(bench_sender sealsend sealsim)
  autoseal_warnings(bench_sender)
endif()
