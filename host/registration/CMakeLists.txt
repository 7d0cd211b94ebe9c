# host/registration/: what ties a photo to the machine: the field mat (its markers' ids and places),
# the camera model (camera.yml) and the mat's place on the machine (machine.yml). Used by sealcal,
# sealpath and the tests.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)

add_library(autoseal_registration STATIC
  src/field_mat.cpp
  src/table_pose.cpp
  src/plane_view.cpp
  src/machine_placement.cpp
  src/field_mat_drawing.cpp
  src/registered_path.cpp
  src/registered_overlay.cpp
  src/camera_file.cpp
  src/calibration.cpp
)
target_include_directories(autoseal_registration PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(autoseal_registration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(autoseal_registration PUBLIC autoseal_vision autoseal_codes_file opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_aruco)
target_compile_features(autoseal_registration PUBLIC cxx_std_20)
autoseal_warnings(autoseal_registration)
