# firmware/app: the firmware application (core + CAN codec + HAL contract), library dr_app.
add_library(dr_app STATIC fw_app.c)
target_include_directories(dr_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_app PUBLIC dr_core dr_can dr_hal_contract PRIVATE dr_warnings)
if(DR_TARGET_CORTEXM AND EXISTS ${PROJECT_SOURCE_DIR}/firmware/check_nofloat.cmake)
  add_custom_command(TARGET dr_app POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DLIB=$<TARGET_FILE:dr_app>
            -P ${PROJECT_SOURCE_DIR}/firmware/check_nofloat.cmake
    COMMENT "dr_app: checking for soft-float helper references" VERBATIM)
endif()
