# firmware/can: CAN codecs (integer float32, the frames table, the ODrive profile, driver
# management). No float, no heap; builds for the host and the Cortex-M4 target.
add_library(dr_can STATIC f32.c frames.c odrive.c drv.c)
if(DR_TARGET_CORTEXM)
  target_compile_definitions(dr_can PRIVATE DR_CAN_NO_TEXT) # frames.c: no names on the board
endif()
target_include_directories(dr_can PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_can PRIVATE dr_warnings)
set_target_properties(dr_can PROPERTIES POSITION_INDEPENDENT_CODE ON)
# the codec is integer-only too: no soft-float helper may be referenced
dr_check_nofloat(dr_can)
