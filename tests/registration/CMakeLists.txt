# tests/registration/: the field mat, the camera model and the sealcal program.
add_executable(field_mat_drawing_tests field_mat_drawing_test.cpp)
target_link_libraries(field_mat_drawing_tests PRIVATE autoseal_registration GTest::gtest_main)
autoseal_warnings(field_mat_drawing_tests)
gtest_discover_tests(field_mat_drawing_tests)

# sealcal mat / board as a subprocess: zlib's crc32 checks the PNG's pHYs chunk independently,
# poppler renders the PDFs back.
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(POPPLER_CPP REQUIRED IMPORTED_TARGET poppler-cpp)
add_executable(sealcal_print_tests sealcal_print_test.cpp)
target_link_libraries(sealcal_print_tests PRIVATE autoseal_registration ZLIB::ZLIB PkgConfig::POPPLER_CPP GTest::gtest_main)
target_compile_definitions(sealcal_print_tests PRIVATE SEALCAL_EXE="$<TARGET_FILE:sealcal>")
add_dependencies(sealcal_print_tests sealcal)
autoseal_warnings(sealcal_print_tests)
gtest_discover_tests(sealcal_print_tests)
