# host/sealsend/: the sealsend program. The session logic is autoseal_sender (host/sender/); this
# is its I/O: Boost.Asio on the port, libserialport for listing and configuring ports, CLI11 for
# options, nlohmann-json for --json, autoseal_output_queue so that no output waits for its reader.
find_package(CLI11 CONFIG REQUIRED)
find_package(Boost REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
# The job log's SHA-256 of the codes file (OpenSSL's EVP API).
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)

# Finding, choosing and configuring the port: a library of its own, so that tests can check how
# `--port auto` chooses without a USB device.
add_library(sealsend_ports STATIC src/serial_port.cpp)
target_include_directories(sealsend_ports PUBLIC src)
target_link_libraries(sealsend_ports PUBLIC PkgConfig::SERIALPORT)
autoseal_warnings(sealsend_ports)

# The machine side of the verbs: opening the port, the machine sessions on it (Machine, the I/O
# loop), the reporter and the interactive jog with its keys. A library of its own so that `sealcal
# teach` runs the same jog (with its own keys added) instead of a copy of it.
add_library(sealsend_machine STATIC
  src/job_runner.cpp
  src/jog_terminal.cpp
  src/job_setup.cpp
  src/machine_commands.cpp
  src/machine_open.cpp
  src/reporter.cpp
)
target_include_directories(sealsend_machine PUBLIC src)
target_link_libraries(sealsend_machine PUBLIC
  sealsend_ports autoseal_sender autoseal_codes_file autoseal_output_queue Boost::headers
  nlohmann_json::nlohmann_json)
autoseal_warnings(sealsend_machine)

# --dry-run's prediction runs the firmware core's path reference (autoseal_core, compiled for the
# host) into host/bead's model: both sit below sealsend, neither knows of sim/. The job log's
# record carries the same prediction, with the controller's settings.
add_executable(sealsend
  src/main.cpp
  src/dry_run.cpp
  src/job_log.cpp
  src/job_prediction.cpp
)
target_link_libraries(sealsend PRIVATE sealsend_machine autoseal_core autoseal_bead CLI11::CLI11
  PkgConfig::LIBCRYPTO)
autoseal_warnings(sealsend)
# GCC 12 reports false null dereferences inside CLI11's string handling (as sealsim notes) and
# inside Boost.Asio's scheduler after inlining; only these translation units include them.
set_source_files_properties(src/main.cpp src/job_runner.cpp src/machine_commands.cpp src/job_setup.cpp
  src/jog_terminal.cpp PROPERTIES
  COMPILE_OPTIONS -Wno-null-dereference)
