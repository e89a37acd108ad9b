# hal/cortexm/host.cmake: how the HOST build gets the Cortex-M4 images (included by
# tests/target/CMakeLists.txt and tools/bench/target.cmake).
#
# Choice: the host build makes its own cortex-m4 build as an ExternalProject in
# <host build>/cortex-m4 (same source tree, cmake/arm-none-eabi.cmake, MinSizeRel like the
# cortex-m4 preset), rebuilt at every host build (BUILD_ALWAYS: ninja makes it a no-op when
# nothing changed). So `cmake --workflow --preset host` alone builds and tests everything, and
# the target test always compares against images built from the same sources as the host side.
# Without arm-none-eabi-gcc no images are built and the target test reports the image missing
# (a failure under CI=true, a skip otherwise). A failing nested build does not fail the host
# build: it removes its images and says so (build_images.cmake), with the same effect.
include(ExternalProject)

find_program(DR_ARM_GCC arm-none-eabi-gcc)
find_program(DR_QEMU_SYSTEM_ARM qemu-system-arm)
find_program(DR_ARM_SIZE arm-none-eabi-size)
set(DR_M4_BINARY_DIR ${CMAKE_BINARY_DIR}/cortex-m4)
set(DR_QEMU_VECTORS_ELF ${DR_M4_BINARY_DIR}/tests/target/dr-qemu-vectors.elf)
set(DR_QEMU_BENCH_ELF ${DR_M4_BINARY_DIR}/tools/bench/dr-qemu-bench.elf)
set(DR_BOARD_ELF ${DR_M4_BINARY_DIR}/hal/cortexm/devreach-stm32f407.elf)
if(NOT DR_QEMU_SYSTEM_ARM)
  set(DR_QEMU_SYSTEM_ARM qemu-system-arm-NOTFOUND)
endif()

set(DR_M4_JOBS 2 CACHE STRING "parallel jobs of the nested cortex-m4 build")
if(TARGET dr_cortexm4_images)
  # already defined by an earlier include (the variables above are set again per directory)
elseif(DR_ARM_GCC)
  ExternalProject_Add(dr_cortexm4_images
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${DR_M4_BINARY_DIR}
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/arm-none-eabi.cmake
               -DCMAKE_BUILD_TYPE=MinSizeRel -DDR_WERROR=${DR_WERROR}
    BUILD_COMMAND ${CMAKE_COMMAND} -DDIR=${DR_M4_BINARY_DIR} -DJOBS=${DR_M4_JOBS}
                  -P ${PROJECT_SOURCE_DIR}/hal/cortexm/build_images.cmake
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    USES_TERMINAL_BUILD ON)
else()
  message(WARNING "arm-none-eabi-gcc not found: no Cortex-M4 images, the target tests will fail "
                  "under CI=true (tools/bootstrap installs gcc-arm-none-eabi)")
  add_custom_target(dr_cortexm4_images)
endif()
