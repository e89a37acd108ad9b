# check_image.cmake: fails when the linked image ELF contains a soft-float helper (the whole
# firmware image, libraries and newlib included, is fixed point). Run after the board image's
# link by hal/cortexm/CMakeLists.txt.
# Usage: cmake -DNM=<arm-none-eabi-nm> -DELF=<image.elf> -P check_image.cmake
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE _syms RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "check_image: ${NM} ${ELF} failed (${_rc})")
endif()
string(REGEX MATCHALL " [TtWw] (__aeabi_[fd][a-z0-9_]*|__aeabi_u?[il]2[fd]|__[a-z]+[sd]f[0-9]?i?[0-9]?)\n"
       _hits "${_syms}")
if(_hits)
  string(REPLACE "\n" "" _hits "${_hits}")
  message(FATAL_ERROR "check_image: ${ELF} contains soft-float helpers:${_hits}")
endif()
message(STATUS "check_image: ${ELF}: no soft-float helper linked")
