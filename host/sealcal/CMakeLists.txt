# host/sealcal/: the `sealcal` program, the set-up a user does once: print the field mat and the
# chessboard, calibrate the camera, check a photo's registration, teach the mat's place on the machine.
# One file per subcommand; main.cpp only registers them.
find_package(CLI11 CONFIG REQUIRED)

add_executable(sealcal
  main.cpp
  teach_command.cpp
)
target_link_libraries(sealcal PRIVATE autoseal_registration CLI11::CLI11)
target_link_libraries(sealcal PRIVATE sealsend_machine)  # teach: sealsend's port, sessions and jog
autoseal_warnings(sealcal)
# GCC 12 reports false null dereferences inside CLI11's string handling (as sealsend and sealsim note).
set_source_files_properties(main.cpp teach_command.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
