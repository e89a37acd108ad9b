# firmware/app: the firmware application (core + CAN codec + HAL contract), library dr_app.
add_library(dr_app STATIC fw_app.c)
target_include_directories(dr_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_app PUBLIC dr_core dr_can dr_hal_contract PRIVATE dr_warnings)
dr_check_nofloat(dr_app)
