# common/: what host and firmware share (direction codes, frame codec, messages). C++14 that
# avr-gcc 5.4 accepts; compiled into the firmware and into every host program.
add_library(autoseal_common STATIC
  src/cobs.cpp
  src/frame.cpp
  src/messages.cpp
)
target_include_directories(autoseal_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
if(AUTOSEAL_TARGET_AVR)
  target_compile_options(autoseal_common PRIVATE -std=gnu++14)
else()
  # The shared code promises C++14; the host compiles it as C++14 too so nothing newer leaks in.
  set_target_properties(autoseal_common PROPERTIES CXX_STANDARD 14 CXX_EXTENSIONS OFF)
endif()
autoseal_warnings(autoseal_common)
