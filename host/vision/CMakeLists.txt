# host/vision/: the photo -> direction-code pipeline, one function per stage (used by sealpath, the
# tests and the benchmark). OpenCV core + imgproc + imgcodecs only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

add_library(autoseal_vision STATIC
  src/vision_error.cpp
  src/photo.cpp
  src/edges.cpp
  src/field_frame.cpp
  src/paper_method.cpp
  src/contour_method.cpp
  src/inset.cpp
  src/lattice.cpp
  src/pipeline.cpp
  src/overlay.cpp
)
target_include_directories(autoseal_vision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(autoseal_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(autoseal_vision PUBLIC autoseal_common autoseal_codes_file opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_features(autoseal_vision PUBLIC cxx_std_20)
autoseal_warnings(autoseal_vision)
