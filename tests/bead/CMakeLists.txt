# tests/bead/: the dispenser's flow, the bead along a path and its figures, and the plot as a PNG.
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
add_executable(bead_tests dispenser_test.cpp bead_profile_test.cpp tool_speed_test.cpp)
target_link_libraries(bead_tests PRIVATE autoseal_bead opencv_core opencv_imgcodecs GTest::gtest_main)
autoseal_warnings(bead_tests)
gtest_discover_tests(bead_tests DISCOVERY_TIMEOUT 30)
