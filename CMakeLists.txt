cmake_minimum_required(VERSION 3.25)
project(devreach VERSION 0.1.0 LANGUAGES C)

option(DR_WERROR   "Treat warnings as errors on project code" ON)
option(DR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

include(DevreachWarnings)

if(DR_TARGET_CORTEXM)
  enable_language(ASM)
  add_subdirectory(firmware)
  add_subdirectory(hal)
  # the QEMU mps2-an386 images of the target tests and of the benchmark (the board build in
  # hal/cortexm pulls in neither; each includes what it needs from hal/cortexm)
  add_subdirectory(tests/target)
  include(tools/bench/target.cmake)
  return()
endif()

include(CTest)
include(DevreachTest)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(Threads REQUIRED)

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(tools)
add_subdirectory(sim)
add_subdirectory(tests)
