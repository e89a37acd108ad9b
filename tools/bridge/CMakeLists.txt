# tools/bridge: devreach-bridge, LCM <-> CAN for the flash target (see bridge_conv.h).
#   dr_bridge_conv   the conversions (hal/linux/lcm_port.h's) and the forwarding loop over any
#                    hal_can_t + lcm_t
#                    (tests/target/test_bridge_conv.c, unit; tests/target/test_bridge_lcm.c, lcm)
#   devreach-bridge  the process (SocketCAN through hal/linux's dr_hal_linux, liblcm)
add_library(dr_bridge_conv STATIC bridge_conv.c bridge.c)
target_include_directories(dr_bridge_conv PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_bridge_conv PUBLIC dr_can dr_lcmtypes dr_hal_contract dr_hal_linux
                      PkgConfig::LCM m PRIVATE dr_warnings)

dr_add_test(NAME test_bridge_conv
  SOURCES ${PROJECT_SOURCE_DIR}/tests/target/test_bridge_conv.c
  LIBS dr_bridge_conv
  LABELS unit)

if(TARGET dr_hal_linux AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/devreach_bridge.c)
  add_executable(devreach-bridge devreach_bridge.c)
  target_link_libraries(devreach-bridge PRIVATE dr_bridge_conv dr_hal_linux dr_lcmtypes
                        PkgConfig::LCM dr_warnings)
else()
  message(STATUS "tools/bridge: dr_hal_linux not defined yet: no devreach-bridge executable")
endif()

if(TARGET dr_hal_inproc)
  dr_add_test(NAME test_bridge_lcm
    SOURCES ${PROJECT_SOURCE_DIR}/tests/target/test_bridge_lcm.c
    LIBS dr_bridge_conv dr_hal_inproc
    LABELS lcm)
endif()

if(TARGET devreach-bridge)
  dr_add_test(NAME test_bridge_cli
    SOURCES ${PROJECT_SOURCE_DIR}/tests/target/test_bridge_cli.c
    LABELS unit
    ARGS $<TARGET_FILE:devreach-bridge>)
  add_dependencies(test_bridge_cli devreach-bridge)
endif()
