# tools/bench/target.cmake: the Cortex-M4 benchmark (not a test).
#   cortex-m4 build (included by the root CMakeLists.txt): dr-qemu-bench.elf, the mps2-an386
#     image that times the core's control tick (dr_cm_image of hal/cortexm/image.cmake);
#   host build (included by tools/bench/CMakeLists.txt): bench_target, which runs that image
#     under qemu -icount shift=0, reads the board image's size report, and prints the figures
#     with PASS/FAIL against the budgets of issue 17 (1,500 instructions per tick worst case for
#     every read-out, flash 48 KB, RAM 22 KB with a 32x32 map counting the stack's high-water
#     mark). Run: build/<preset>/tools/bench/bench_target
if(DR_TARGET_CORTEXM)
  include(${PROJECT_SOURCE_DIR}/hal/cortexm/image.cmake)
  if(TARGET dr_core)
    add_executable(dr-qemu-bench ${PROJECT_SOURCE_DIR}/tools/bench/bench_target_image.c
                   ${PROJECT_SOURCE_DIR}/tests/target/qemu_harness.c)
    target_link_libraries(dr-qemu-bench PRIVATE dr_core)
    set_target_properties(dr-qemu-bench PROPERTIES
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools/bench)
    dr_cm_image(dr-qemu-bench mps2_an386)
    # profile images (not run by bench_target): one session of one read-out, 1,600 ticks (the
    # first TARGET and HAND fixations), for tools/bench/m4_profile.py --root bench_tick; fired:
    # spread's with the body-change detector on at s = 1 (session local_linear+spread+fired)
    foreach(_ro nearest:0 bilinear:1 local_linear:2 spread:2 fired:2)
      string(REPLACE ":" ";" _ro ${_ro})
      list(GET _ro 0 _name)
      list(GET _ro 1 _id)
      add_executable(dr-qemu-bench-prof-${_name} ${PROJECT_SOURCE_DIR}/tools/bench/bench_target_image.c
                     ${PROJECT_SOURCE_DIR}/tests/target/qemu_harness.c)
      target_link_libraries(dr-qemu-bench-prof-${_name} PRIVATE dr_core)
      target_compile_definitions(dr-qemu-bench-prof-${_name} PRIVATE N_TICKS=1600u
                                 DR_BENCH_PROFILE_READOUT=${_id})
      if(_name STREQUAL "spread" OR _name STREQUAL "fired")
        target_compile_definitions(dr-qemu-bench-prof-${_name} PRIVATE DR_BENCH_PROFILE_SPREAD)
      endif()
      if(_name STREQUAL "fired") # the detector on at s = 1 (bench_readout's spread 2)
        target_compile_definitions(dr-qemu-bench-prof-${_name} PRIVATE DR_BENCH_PROFILE_FIRED)
      endif()
      set_target_properties(dr-qemu-bench-prof-${_name} PROPERTIES
        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tools/bench)
      dr_cm_image(dr-qemu-bench-prof-${_name} mps2_an386)
    endforeach()
  endif()
  return()
endif()

include(${PROJECT_SOURCE_DIR}/hal/cortexm/host.cmake)
add_executable(bench_target ${CMAKE_CURRENT_LIST_DIR}/bench_target.c)
target_link_libraries(bench_target PRIVATE dr_warnings)
target_compile_definitions(bench_target PRIVATE
  DR_QEMU_DEFAULT="${DR_QEMU_SYSTEM_ARM}"
  DR_BENCH_ELF_DEFAULT="${DR_QEMU_BENCH_ELF}"
  DR_BOARD_ELF_DEFAULT="${DR_BOARD_ELF}"
  DR_SIZE_DEFAULT="${DR_ARM_SIZE}"
  DR_APP_ELF_DEFAULT="${DR_M4_BINARY_DIR}/tests/target/dr-qemu-app.elf")
add_dependencies(bench_target dr_cortexm4_images)
