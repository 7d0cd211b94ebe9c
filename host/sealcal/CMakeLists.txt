# host/sealcal/: the `sealcal` program, the set-up a user does once: print the field mat and the
# chessboard, calibrate the camera, check a photo's registration, teach the mat's place on the machine.
# One file per subcommand; main.cpp only registers them.
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SEALCAL_PRINT REQUIRED IMPORTED_TARGET cairo libpng)  # mat/board: PDF, PNG with pHYs

add_executable(sealcal
  main.cpp
  print_output.cpp
  mat_command.cpp
  board_command.cpp
  camera_command.cpp
  check_command.cpp
  teach_command.cpp
)
target_link_libraries(sealcal PRIVATE autoseal_registration CLI11::CLI11)
target_link_libraries(sealcal PRIVATE autoseal_codes_file PkgConfig::SEALCAL_PRINT)
target_link_libraries(sealcal PRIVATE sealsend_machine)  # teach: sealsend's port, sessions and jog
autoseal_warnings(sealcal)
# GCC 12 reports a false null dereference inside CLI11's string splitting (as sealsim notes); every
# sealcal file includes CLI11 through commands.h.
target_compile_options(sealcal PRIVATE -Wno-null-dereference)
