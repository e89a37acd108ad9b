# firmware/: fixed-point core (no float, no double, no heap).
#   core.cmake   the core library dr_core (controller, ramp, map, learning loop, persistence)
#   can/         CAN frame codecs (ODrive CANSimple profile, devreach's own frames)
#   app/         the firmware application: the core wired to the HAL contract
#   check_nofloat.cmake  dr_check_nofloat(<target>): the Cortex-M4 build's no-float check
include(${CMAKE_CURRENT_SOURCE_DIR}/check_nofloat.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/core.cmake OPTIONAL)
foreach(sub can app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
