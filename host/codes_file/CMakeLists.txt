# host/codes_file/: the CODES.txt format (header + one direction code per line), written by sealpath and
# read by sealsend; also the atomic file writer every host tool uses for its outputs, and gcode.h: the
# same path as G-code for a GRBL dispensing table (sealpath --gcode).
add_library(autoseal_codes_file STATIC
  src/codes_file.cpp
  src/atomic_write.cpp
  src/gcode.cpp
)
target_include_directories(autoseal_codes_file PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_codes_file PUBLIC autoseal_common)
target_compile_features(autoseal_codes_file PUBLIC cxx_std_20)
autoseal_warnings(autoseal_codes_file)
