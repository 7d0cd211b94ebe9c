# libFuzzer targets over the frame and message decoders (preset `fuzz`, clang, ASan + UBSan).
foreach(fuzzer frame_decoder_fuzz message_decoder_fuzz)
  add_executable(${fuzzer} ${fuzzer}.cpp)
  target_link_libraries(${fuzzer} PRIVATE autoseal_common)
  target_compile_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
  target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer,address,undefined)
  autoseal_warnings(${fuzzer})
endforeach()
target_compile_options(autoseal_common PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
