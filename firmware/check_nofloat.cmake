# check_nofloat.cmake: fails when the static library LIB references a soft-float helper.
# Usage: cmake -DNM=<arm-none-eabi-nm> -DLIB=<libdr_core.a> -P check_nofloat.cmake
execute_process(COMMAND ${NM} -u ${LIB} OUTPUT_VARIABLE _undef RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "check_nofloat: ${NM} -u ${LIB} failed (${_rc})")
endif()
string(REGEX MATCHALL "__aeabi_[fd][a-z0-9_]*|__aeabi_u?[il]2[fd]|__[a-z]+[sd]f[0-9]?i?[0-9]?" _hits "${_undef}")
if(_hits)
  list(REMOVE_DUPLICATES _hits)
  message(FATAL_ERROR "check_nofloat: ${LIB} references soft-float helpers: ${_hits}")
endif()
string(REGEX MATCHALL "U [A-Za-z_0-9]+" _all "${_undef}")
list(LENGTH _all _n)
message(STATUS "check_nofloat: ${LIB}: no soft-float helper among ${_n} undefined symbols")
