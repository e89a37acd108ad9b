# firmware/core.cmake: the fixed-point firmware core, static library dr_core (no float, no
# double, no heap, no OS calls). Included by firmware/CMakeLists.txt.
add_library(dr_core STATIC
  ${CMAKE_CURRENT_LIST_DIR}/core.c
  ${CMAKE_CURRENT_LIST_DIR}/crc32.c
  ${CMAKE_CURRENT_LIST_DIR}/field.c
  ${CMAKE_CURRENT_LIST_DIR}/learn.c
  ${CMAKE_CURRENT_LIST_DIR}/map.c
  ${CMAKE_CURRENT_LIST_DIR}/persist.c
  ${CMAKE_CURRENT_LIST_DIR}/prng.c
  ${CMAKE_CURRENT_LIST_DIR}/ramp.c
  ${CMAKE_CURRENT_LIST_DIR}/safety.c)
target_include_directories(dr_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_core PUBLIC dr_hal_contract PRIVATE dr_warnings)
if(NOT DR_TARGET_CORTEXM)
  # the core's own switch for a bigger map on the host would go here (DR_MAP_MAX_DIM); 32 for now
endif()

if(DR_TARGET_CORTEXM)
  # Proof of "no float": libdr_core.a built with -mfloat-abi=soft must not reference any
  # soft-float helper (__aeabi_f*, __aeabi_d*, or libgcc's __*sf*/__*df* routines).
  add_custom_command(TARGET dr_core POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:dr_core>
            -P ${CMAKE_CURRENT_LIST_DIR}/check_nofloat.cmake
    COMMENT "dr_core: checking for soft-float helper references"
    VERBATIM)
endif()
