# check_image.cmake: fails when the vector table of the linked image ELF misses a handler. Run
# after the board image's link by hal/cortexm/CMakeLists.txt (its soft-float check is
# firmware/check_nofloat.cmake's dr_check_nofloat).
# Usage: cmake -DELF=<image.elf> -DOBJCOPY=<arm-none-eabi-objcopy> -DN_VECTORS=<n>
#        -P check_image.cmake
# The vector table holds n words (initial SP + n - 1 handlers) and none of them is 0 but the
# architecture's reserved slots (vectors 7-10 and 13): a handler missing from the table would
# be a jump to address 0.
if(NOT OBJCOPY OR NOT N_VECTORS OR NOT ELF)
  message(FATAL_ERROR "check_image: give -DELF, -DOBJCOPY and -DN_VECTORS")
endif()
set(_bin ${ELF}.isr_vector.bin)
execute_process(COMMAND ${OBJCOPY} -O binary -j .isr_vector ${ELF} ${_bin} RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "check_image: cannot extract .isr_vector from ${ELF}")
endif()
file(SIZE ${_bin} _size)
math(EXPR _want "${N_VECTORS} * 4")
if(NOT _size EQUAL _want)
  message(FATAL_ERROR "check_image: .isr_vector is ${_size} bytes, want ${_want}")
endif()
file(READ ${_bin} _hex HEX)
math(EXPR _last "${N_VECTORS} - 1")
foreach(v RANGE 0 ${_last})
  math(EXPR _at "${v} * 8")
  string(SUBSTRING "${_hex}" ${_at} 8 _word)
  if(_word STREQUAL "00000000" AND NOT v MATCHES "^(7|8|9|10|13)$")
    message(FATAL_ERROR "check_image: vector ${v} of ${ELF} is 0")
  endif()
endforeach()
file(REMOVE ${_bin})
message(STATUS "check_image: ${N_VECTORS} vectors, none missing")
