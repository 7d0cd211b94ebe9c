# host/sender/: the streaming session of sealsend (handshake, window and credit, go-back-N,
# adaptive timeout, heartbeats, stop-and-wait commands, reset and link-loss detection) as a pure
# state machine: bytes, time and user requests in, frames and reports out. No I/O here.
add_library(autoseal_sender STATIC
  src/exit_code.cpp
  src/rtt_estimator.cpp
  src/session.cpp
  src/text_format.cpp
)
target_include_directories(autoseal_sender PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(autoseal_sender PUBLIC autoseal_common)
target_compile_features(autoseal_sender PUBLIC cxx_std_20)
autoseal_warnings(autoseal_sender)
