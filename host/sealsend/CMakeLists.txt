# host/sealsend/: the sealsend program. The session logic is autoseal_sender (host/sender/); this
# is its I/O: Boost.Asio on the port, libserialport for listing and configuring ports, CLI11 for
# options, nlohmann-json for --json.
find_package(CLI11 CONFIG REQUIRED)
find_package(Boost REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)

add_executable(sealsend
  src/main.cpp
  src/dry_run.cpp
  src/job_runner.cpp
  src/reporter.cpp
  src/serial_port.cpp
)
target_link_libraries(sealsend PRIVATE
  autoseal_sender autoseal_codes_file CLI11::CLI11 Boost::headers nlohmann_json::nlohmann_json
  PkgConfig::SERIALPORT)
autoseal_warnings(sealsend)
# GCC 12 reports false null dereferences inside CLI11's string handling (as sealsim notes) and
# inside Boost.Asio's scheduler after inlining; only these two translation units include them.
set_source_files_properties(src/main.cpp src/job_runner.cpp PROPERTIES
  COMPILE_OPTIONS -Wno-null-dereference)
