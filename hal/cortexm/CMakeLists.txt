# hal/cortexm/: the Cortex-M4 port (built by the cortex-m4 preset only).
#   dr_cm_rt        C start-up (crt.c), semihosting, SysTick clock: every Cortex-M image
#   dr_hal_cortexm  STM32F405/407: bxCAN driver (+ its pure parts), flash slots, CAN head port
#   devreach-stm32f407.elf/.bin/.hex   the board image (board/stm32f407/), size report at build
#   the QEMU mps2-an386 images: tests/target (dr-qemu-vectors.elf) and tools/bench/target.cmake
#   (dr-qemu-bench.elf), added from here so that the cortex-m4 build makes them all.
# The host build reaches these images through hal/cortexm/host.cmake (an ExternalProject).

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

# dr_cm_image(<target> <board>): link <target> as a bare-metal image for board/<board>/
# (vector table + linker script), emit <name>.bin and <name>.hex beside the .elf, print the
# size report (arm-none-eabi-size, Berkeley: flash = text + data, RAM = data + bss + stack).
function(dr_cm_image tgt board)
  set(_b ${PROJECT_SOURCE_DIR}/hal/cortexm/board/${board})
  file(GLOB _ld ${_b}/*.ld)
  target_sources(${tgt} PRIVATE ${_b}/vectors.c)
  target_link_libraries(${tgt} PRIVATE dr_cm_rt dr_warnings)
  target_include_directories(${tgt} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${tgt} PRIVATE -T${_ld} -nostartfiles
                      -Wl,-Map=$<TARGET_FILE_DIR:${tgt}>/$<TARGET_FILE_BASE_NAME:${tgt}>.map
                      -Wl,--print-memory-usage)
  set_target_properties(${tgt} PROPERTIES SUFFIX .elf LINK_DEPENDS ${_ld})
  add_custom_command(TARGET ${tgt} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${tgt}>
            $<TARGET_FILE_DIR:${tgt}>/$<TARGET_FILE_BASE_NAME:${tgt}>.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${tgt}>
            $<TARGET_FILE_DIR:${tgt}>/$<TARGET_FILE_BASE_NAME:${tgt}>.hex
    COMMAND ${CMAKE_COMMAND} -E echo "size report of $<TARGET_FILE_NAME:${tgt}> (flash = text + data, RAM = data + bss):"
    COMMAND ${CMAKE_SIZE} --format=berkeley $<TARGET_FILE:${tgt}>
    VERBATIM)
endfunction()

# The board image: the firmware application on SysTick, bxCAN and flash slots.
if(TARGET dr_app AND TARGET dr_can AND TARGET dr_core)
  add_executable(devreach-stm32f407 board/stm32f407/main.c board/stm32f407/board.c)
  target_link_libraries(devreach-stm32f407 PRIVATE dr_hal_cortexm dr_app dr_can dr_core)
  dr_cm_image(devreach-stm32f407 stm32f407)
  # the whole image (libraries and newlib included) links no soft-float helper, and its vector
  # table (SP + 15 system vectors + 82 IRQs) has every handler
  add_custom_command(TARGET devreach-stm32f407 POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DELF=$<TARGET_FILE:devreach-stm32f407>
            -DOBJCOPY=${CMAKE_OBJCOPY} -DN_VECTORS=98
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
    VERBATIM)
else()
  message(STATUS "hal/cortexm: dr_app/dr_can/dr_core not all defined yet: no board image")
endif()

# The QEMU mps2-an386 images (target tests, benchmark).
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/target ${CMAKE_BINARY_DIR}/tests/target)
if(EXISTS ${PROJECT_SOURCE_DIR}/tools/bench/target.cmake)
  include(${PROJECT_SOURCE_DIR}/tools/bench/target.cmake)
endif()
