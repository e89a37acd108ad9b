# hal/cortexm/image.cmake: dr_cm_image(), how a Cortex-M4 build links a bare-metal image for one
# of the boards under hal/cortexm/board/. Included by hal/cortexm/CMakeLists.txt (the board
# image), tests/target (the QEMU test images) and tools/bench/target.cmake (the benchmark
# image).
include_guard(GLOBAL)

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

