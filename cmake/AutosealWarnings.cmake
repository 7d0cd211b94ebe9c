# autoseal_warnings(target): the project's warning set, as errors when AUTOSEAL_WERROR is on.
function(autoseal_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wconversion -Wsign-conversion
    -Wcast-align -Wdouble-promotion -Wformat=2)
  if(NOT AUTOSEAL_TARGET_AVR)
    target_compile_options(${target} PRIVATE -Wnull-dereference)  # avr-gcc 5.4 lacks it
  endif()
  if(AUTOSEAL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
