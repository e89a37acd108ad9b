# tests/target/: the core under QEMU mps2-an386 (label target) and the host tests of the
# Cortex-M port's pure parts (label unit).
#
# One vector source set (tv*.c) is compiled twice:
#   - in the cortex-m4 build (added by the root CMakeLists.txt; images linked by dr_cm_image of
#     hal/cortexm/image.cmake): dr-qemu-vectors.elf, which prints every group through
#     semihosting;
#   - in the host build: test_target_vectors, which computes the same groups, runs QEMU on that
#     image and compares the outputs byte for byte.
# The host build gets the image from its own cortex-m4 ExternalProject (hal/cortexm/host.cmake).
set(_tv_sources tv.c tv_fixed.c)
set(_tv_libs)
if(TARGET dr_core)
  list(APPEND _tv_sources tv_core.c tv_recorded.c)
  list(APPEND _tv_libs dr_core)
endif()

if(DR_TARGET_CORTEXM)
  include(${PROJECT_SOURCE_DIR}/hal/cortexm/image.cmake)
  add_executable(dr-qemu-vectors ${_tv_sources} qemu_vectors_main.c)
  target_link_libraries(dr-qemu-vectors PRIVATE ${_tv_libs})
  if(TARGET dr_core)
    target_compile_definitions(dr-qemu-vectors PRIVATE DR_TV_WITH_CORE=1)
  endif()
  dr_cm_image(dr-qemu-vectors mps2_an386)
  # qemu_harness.c: the check lines, verdict and stack mark every image below prints
  add_executable(dr-qemu-port qemu_port_main.c qemu_harness.c)
  dr_cm_image(dr-qemu-port mps2_an386)
  add_executable(dr-qemu-bxcan qemu_bxcan_main.c qemu_harness.c)
  target_link_libraries(dr-qemu-bxcan PRIVATE dr_hal_cortexm)
  dr_cm_image(dr-qemu-bxcan mps2_an386)
  if(TARGET dr_core)
    add_executable(dr-qemu-flash qemu_flash_main.c qemu_harness.c)
    target_link_libraries(dr-qemu-flash PRIVATE dr_hal_cortexm dr_core)
    dr_cm_image(dr-qemu-flash mps2_an386)
  endif()
  if(TARGET dr_app AND TARGET dr_can)
    add_executable(dr-qemu-app qemu_app_main.c qemu_harness.c
                   ${PROJECT_SOURCE_DIR}/hal/cortexm/can_head.c)
    target_link_libraries(dr-qemu-app PRIVATE dr_app dr_can dr_core)
    dr_cm_image(dr-qemu-app mps2_an386)
  endif()
  return()
endif()

include(${PROJECT_SOURCE_DIR}/hal/cortexm/host.cmake)

dr_add_test(NAME test_target_vectors
  SOURCES test_target_vectors.c ${_tv_sources}
  LIBS ${_tv_libs}
  LABELS target
  ARGS --qemu ${DR_QEMU_SYSTEM_ARM} --image ${DR_QEMU_VECTORS_ELF}
       --dump ${CMAKE_CURRENT_BINARY_DIR}/vectors.txt
  TIMEOUT 300)
if(TARGET dr_core)
  target_compile_definitions(test_target_vectors PRIVATE DR_TV_WITH_CORE=1)
endif()
set_tests_properties(test_target_vectors PROPERTIES SKIP_RETURN_CODE 77)
add_dependencies(test_target_vectors dr_cortexm4_images)

# The port's SysTick clock and semihosting on the emulated Cortex-M4 (label target).
dr_add_test(NAME test_target_port
  SOURCES test_target_qemu.c
  LABELS target
  ARGS --qemu ${DR_QEMU_SYSTEM_ARM} --image ${DR_M4_BINARY_DIR}/tests/target/dr-qemu-port.elf
       --expect "INFO semihosting log line, value -42"
  TIMEOUT 120)
set_tests_properties(test_target_port PROPERTIES SKIP_RETURN_CODE 77)
add_dependencies(test_target_port dr_cortexm4_images)

# The bxCAN driver against a register-level model of the controller (label target).
dr_add_test(NAME test_target_bxcan
  SOURCES test_target_qemu.c
  LABELS target
  ARGS --qemu ${DR_QEMU_SYSTEM_ARM} --image ${DR_M4_BINARY_DIR}/tests/target/dr-qemu-bxcan.elf
  TIMEOUT 120)
set_tests_properties(test_target_bxcan PROPERTIES SKIP_RETURN_CODE 77)
add_dependencies(test_target_bxcan dr_cortexm4_images)

# The flash slots and the map persistence against a model of the flash interface (label target).
if(TARGET dr_core)
  dr_add_test(NAME test_target_flash
    SOURCES test_target_qemu.c
    LABELS target
    ARGS --qemu ${DR_QEMU_SYSTEM_ARM} --image ${DR_M4_BINARY_DIR}/tests/target/dr-qemu-flash.elf
    TIMEOUT 120)
  set_tests_properties(test_target_flash PROPERTIES SKIP_RETURN_CODE 77)
  add_dependencies(test_target_flash dr_cortexm4_images)
endif()

# The firmware application as the board wires it, on the emulated Cortex-M4, against a
# loopback bus with virtual ODrive drivers and head (label target).
if(TARGET dr_app)
  dr_add_test(NAME test_target_app
    SOURCES test_target_qemu.c
    LABELS target
    ARGS --qemu ${DR_QEMU_SYSTEM_ARM} --image ${DR_M4_BINARY_DIR}/tests/target/dr-qemu-app.elf
    TIMEOUT 120)
  set_tests_properties(test_target_app PROPERTIES SKIP_RETURN_CODE 77)
  add_dependencies(test_target_app dr_cortexm4_images)
endif()

# Pure parts of the bxCAN driver, on the host (label unit).
dr_add_test(NAME test_bxcan_calc
  SOURCES test_bxcan_calc.c ${PROJECT_SOURCE_DIR}/hal/cortexm/bxcan_calc.c
  LABELS unit)

# The CAN head port of the board (fixations in, gaze and status out), on the host (label unit).
if(TARGET dr_can)
  dr_add_test(NAME test_can_head
    SOURCES test_can_head.c ${PROJECT_SOURCE_DIR}/hal/cortexm/can_head.c
    LIBS dr_can
    LABELS unit)
endif()
