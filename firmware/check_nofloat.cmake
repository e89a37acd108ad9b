# check_nofloat.cmake: the one no-float check of the Cortex-M4 build: a library or an image
# built for the target must not reference (library) or contain (image) a soft-float helper
# (__aeabi_f*, __aeabi_d*, the int<->float conversions, libgcc's __*sf*/__*df* routines).
#
# Included (firmware/CMakeLists.txt): defines
#   dr_check_nofloat(<target>)  after <target> is built, check it (Cortex-M builds only; a
#                               STATIC_LIBRARY's undefined symbols, an EXECUTABLE's defined ones)
# Run as a script by that check:
#   cmake -DNM=<arm-none-eabi-nm> -DLIB=<lib.a> -P check_nofloat.cmake   (undefined references)
#   cmake -DNM=<arm-none-eabi-nm> -DELF=<image.elf> -P check_nofloat.cmake   (linked symbols)
set(_dr_softfloat_re "__aeabi_[fd][a-z0-9_]*|__aeabi_u?[il]2[fd]|__[a-z]+[sd]f[0-9]?i?[0-9]?")

if(NOT CMAKE_SCRIPT_MODE_FILE)
  function(dr_check_nofloat tgt)
    if(NOT DR_TARGET_CORTEXM)
      return()
    endif()
    get_target_property(_type ${tgt} TYPE)
    if(_type STREQUAL "EXECUTABLE")
      set(_what ELF)
    else()
      set(_what LIB)
    endif()
    add_custom_command(TARGET ${tgt} POST_BUILD
      COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -D${_what}=$<TARGET_FILE:${tgt}>
              -P ${CMAKE_CURRENT_FUNCTION_LIST_FILE}
      COMMENT "${tgt}: checking for soft-float helpers"
      VERBATIM)
  endfunction()
  return()
endif()

if(LIB)
  execute_process(COMMAND ${NM} -u ${LIB} OUTPUT_VARIABLE _undef RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "check_nofloat: ${NM} -u ${LIB} failed (${_rc})")
  endif()
  string(REGEX MATCHALL "${_dr_softfloat_re}" _hits "${_undef}")
  if(_hits)
    list(REMOVE_DUPLICATES _hits)
    message(FATAL_ERROR "check_nofloat: ${LIB} references soft-float helpers: ${_hits}")
  endif()
  string(REGEX MATCHALL "U [A-Za-z_0-9]+" _all "${_undef}")
  list(LENGTH _all _n)
  message(STATUS "check_nofloat: ${LIB}: no soft-float helper among ${_n} undefined symbols")
elseif(ELF)
  execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE _syms RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "check_nofloat: ${NM} ${ELF} failed (${_rc})")
  endif()
  string(REGEX MATCHALL " [TtWw] (${_dr_softfloat_re})\n" _hits "${_syms}")
  if(_hits)
    string(REPLACE "\n" "" _hits "${_hits}")
    message(FATAL_ERROR "check_nofloat: ${ELF} contains soft-float helpers:${_hits}")
  endif()
  message(STATUS "check_nofloat: ${ELF}: no soft-float helper linked")
else()
  message(FATAL_ERROR "check_nofloat: give -DLIB=<library> or -DELF=<image>")
endif()
