# host/sender/: the streaming session of sealsend as a pure state machine: bytes, time and user
# requests in, frames and reports out. No I/O here. Its parts: link (seq numbers, writing),
# handshake, code_stream (window and credit, go-back-N, adaptive timeout), command_channel
# (stop-and-wait commands), verdict (how the job ended); session wires them. Beside the job:
# machine_session (HOME, MOVE_TO, JOG, settings, STATUS), machine_frame (mm, counts, lattice,
# travel) and settings_table (the parameter list's names, ranges and the settings file).
add_library(autoseal_sender STATIC
  src/code_stream.cpp
  src/command_channel.cpp
  src/connect_wait.cpp
  src/exit_code.cpp
  src/foreign_firmware.cpp
  src/handshake.cpp
  src/link.cpp
  src/machine_frame.cpp
  src/machine_session.cpp
  src/rtt_estimator.cpp
  src/session.cpp
  src/session_answers.cpp
  src/settings_table.cpp
  src/text_format.cpp
  src/verdict.cpp
)
target_include_directories(autoseal_sender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_sender PUBLIC autoseal_common)
target_compile_features(autoseal_sender PUBLIC cxx_std_20)
autoseal_warnings(autoseal_sender)
