# firmware/core.cmake: the fixed-point firmware core, static library dr_core (no float, no
# double, no heap, no OS calls). Included by firmware/CMakeLists.txt.
add_library(dr_core STATIC
  ${CMAKE_CURRENT_LIST_DIR}/core.c
  ${CMAKE_CURRENT_LIST_DIR}/crc32.c
  ${CMAKE_CURRENT_LIST_DIR}/field.c
  ${CMAKE_CURRENT_LIST_DIR}/learn.c
  ${CMAKE_CURRENT_LIST_DIR}/learn_rule.c
  ${CMAKE_CURRENT_LIST_DIR}/map.c
  ${CMAKE_CURRENT_LIST_DIR}/persist.c
  ${CMAKE_CURRENT_LIST_DIR}/prng.c
  ${CMAKE_CURRENT_LIST_DIR}/ramp.c
  ${CMAKE_CURRENT_LIST_DIR}/safety.c)
target_include_directories(dr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_core PUBLIC dr_hal_contract PRIVATE dr_warnings)
# Largest map side (firmware/map.h). 32 on the target (16 KB of cells); a host build may raise
# it (at most 64) for experiments with finer grids: cmake -DDR_MAP_MAX_DIM=64 ...
set(DR_MAP_MAX_DIM 32 CACHE STRING "largest motor-motor map side (cells), 2..64")
if(NOT DR_MAP_MAX_DIM MATCHES "^[0-9]+$" OR DR_MAP_MAX_DIM LESS 2 OR DR_MAP_MAX_DIM GREATER 64)
  message(FATAL_ERROR "DR_MAP_MAX_DIM must be 2..64 (got '${DR_MAP_MAX_DIM}')")
endif()
if(DR_TARGET_CORTEXM AND DR_MAP_MAX_DIM GREATER 32)
  message(FATAL_ERROR "DR_MAP_MAX_DIM > 32 does not fit the Cortex-M4 RAM budget")
endif()
if(NOT DR_MAP_MAX_DIM EQUAL 32)
  target_compile_definitions(dr_core PUBLIC DR_MAP_MAX_DIM=${DR_MAP_MAX_DIM})
endif()

# Proof of "no float": libdr_core.a built with -mfloat-abi=soft must not reference any
# soft-float helper (check_nofloat.cmake; Cortex-M builds).
dr_check_nofloat(dr_core)
