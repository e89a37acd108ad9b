# hal/cortexm/: the Cortex-M4 port (built by the cortex-m4 preset only).
#   dr_cm_rt        C start-up (crt.c), semihosting, SysTick clock: every Cortex-M image
#   dr_hal_cortexm  STM32F405/407: bxCAN driver (+ its pure parts), flash slots, CAN head port
#   dr_cm_image()   image.cmake: link a target as a bare-metal image for a board
#   devreach-stm32f407.elf/.bin/.hex   the board image (board/stm32f407/), size report at build
# No test or bench is built from here: tests/target and tools/bench/target.cmake make their
# QEMU mps2-an386 images with dr_cm_image (the root CMakeLists.txt adds them to the cortex-m4
# build), and the host build reaches every image through hal/cortexm/host.cmake (an
# ExternalProject).

add_library(dr_cm_rt STATIC crt.c semihost.c systick.c)
target_include_directories(dr_cm_rt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_cm_rt PUBLIC dr_hal_contract PRIVATE dr_warnings)

set(_stm32_sources bxcan_calc.c bxcan.c flash_f4.c)
if(TARGET dr_can AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/can_head.c)
  list(APPEND _stm32_sources can_head.c)
endif()
add_library(dr_hal_cortexm STATIC ${_stm32_sources})
target_include_directories(dr_hal_cortexm PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_hal_cortexm PUBLIC dr_hal_contract dr_cm_rt PRIVATE dr_warnings)
if(TARGET dr_can)
  target_link_libraries(dr_hal_cortexm PUBLIC dr_can)
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/image.cmake)

# The board image: the firmware application on SysTick, bxCAN and flash slots.
if(TARGET dr_app AND TARGET dr_can AND TARGET dr_core)
  add_executable(devreach-stm32f407 board/stm32f407/main.c board/stm32f407/board.c)
  target_link_libraries(devreach-stm32f407 PRIVATE dr_hal_cortexm dr_app dr_can dr_core)
  dr_cm_image(devreach-stm32f407 stm32f407)
  # the whole image (libraries and newlib included) links no soft-float helper
  # (firmware/check_nofloat.cmake), and its vector table (SP + 15 system vectors + 82 IRQs)
  # has every handler
  dr_check_nofloat(devreach-stm32f407)
  add_custom_command(TARGET devreach-stm32f407 POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:devreach-stm32f407>
            -DOBJCOPY=${CMAKE_OBJCOPY} -DN_VECTORS=98
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
    VERBATIM)
else()
  message(STATUS "hal/cortexm: dr_app/dr_can/dr_core not all defined yet: no board image")
endif()
