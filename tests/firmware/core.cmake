# tests/firmware/core.cmake: unit tests of the firmware core (label unit), one per source file.
foreach(_t crc32 prng ramp field map learn_rule safety learn persist core)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/test_${_t}.c)
    dr_add_test(NAME test_fw_${_t} SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_${_t}.c
                LABELS unit LIBS dr_core m TIMEOUT 300)
  endif()
endforeach()
# Second guard of "no float, no heap, no OS": the firmware sources themselves, comments and
# strings stripped, must not name float/double/malloc/free/... nor include a non-contract header.
file(GLOB _dr_fw_sources ${PROJECT_SOURCE_DIR}/common/fixed.h ${PROJECT_SOURCE_DIR}/common/dims.h
     ${PROJECT_SOURCE_DIR}/firmware/*.c ${PROJECT_SOURCE_DIR}/firmware/*.h
     ${PROJECT_SOURCE_DIR}/firmware/can/*.c ${PROJECT_SOURCE_DIR}/firmware/can/*.h
     ${PROJECT_SOURCE_DIR}/firmware/app/*.c ${PROJECT_SOURCE_DIR}/firmware/app/*.h)
dr_add_test(NAME test_fw_rules SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_rules.c LABELS unit
            ARGS ${_dr_fw_sources} TIMEOUT 30)
