# tests/fuzz: fuzz harnesses of every decoder of outside data (tests/fuzz/README.md).
#   Normal host build (gcc): fuzz_<name>_replay, ctest label unit: the seed corpus
#     (corpus/<name>/), every found crash (regress/<name>/) and a bounded deterministic set of
#     mutations through the harness; fuzz_mkseeds regenerates corpus/ from the encoders.
#   -DDR_FUZZ=ON (clang, build/fuzz, configured by tools/fuzz-soak): fuzz_<name>, libFuzzer
#     executables with ASan and UBSan.
option(DR_FUZZ "Build the libFuzzer harnesses (clang) instead of their replay tests" OFF)
set(DR_FUZZ_MUTATIONS 10000 CACHE STRING "mutated inputs per replay test")

set(_fz ${CMAKE_CURRENT_SOURCE_DIR})

# dr_fuzz_harness(<name> SOURCES <extra sources...> LIBS <libs...> DEFS <defines...>
#                  [MUTATIONS n]): fuzz_<name>.c + the rest.
function(dr_fuzz_harness name)
  cmake_parse_arguments(H "" "MUTATIONS" "SOURCES;LIBS;DEFS" ${ARGN})
  if(NOT H_MUTATIONS)
    set(H_MUTATIONS ${DR_FUZZ_MUTATIONS})
  endif()
  foreach(lib ${H_LIBS})
    if(NOT TARGET ${lib} AND NOT lib STREQUAL "m")
      message(STATUS "tests/fuzz: ${name} skipped (no target ${lib} yet)")
      return()
    endif()
  endforeach()
  if(DR_FUZZ)
    add_executable(fuzz_${name} ${_fz}/fuzz_${name}.c ${H_SOURCES})
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(fuzz_${name} PRIVATE dr_warnings ${H_LIBS})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined
                           -fno-omit-frame-pointer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_definitions(fuzz_${name} PRIVATE ${H_DEFS})
    set_property(GLOBAL APPEND PROPERTY DR_FUZZ_HARNESSES ${name})
  else()
    dr_add_test(NAME fuzz_${name}_replay
      SOURCES ${_fz}/fuzz_${name}.c ${_fz}/replay_main.c ${H_SOURCES}
      LABELS unit
      LIBS ${H_LIBS}
      ARGS --mutations ${H_MUTATIONS} ${_fz}/corpus/${name} ${_fz}/regress/${name}
      TIMEOUT 120)
    target_compile_definitions(fuzz_${name}_replay PRIVATE ${H_DEFS})
  endif()
endfunction()

dr_fuzz_harness(can LIBS dr_can)
dr_fuzz_harness(f32 LIBS dr_can m)
# the LCM decoders, and hal/linux's fixation intake when that port is built
if(TARGET dr_hal_linux)
  dr_fuzz_harness(lcm LIBS dr_lcmtypes dr_hal_linux DEFS DR_FUZZ_HAVE_HAL_LINUX=1)
  dr_fuzz_harness(socketcan LIBS dr_hal_linux)
else()
  dr_fuzz_harness(lcm LIBS dr_lcmtypes)
endif()
dr_fuzz_harness(map_load LIBS dr_core dr_hal_inproc)
# (each app input runs up to 256 operations and thousands of control ticks: fewer mutations)
dr_fuzz_harness(app LIBS dr_app dr_hal_inproc MUTATIONS 2000)
dr_fuzz_harness(sim_drv SOURCES ${PROJECT_SOURCE_DIR}/sim/drivers.c ${PROJECT_SOURCE_DIR}/sim/plant.c
                LIBS m)
dr_fuzz_harness(plant SOURCES ${PROJECT_SOURCE_DIR}/sim/plant.c LIBS m)
# the gaze request: LCM devreach_gaze_request_t and the CAN Gaze_Request frame (devreach-bridge)
dr_fuzz_harness(gaze LIBS dr_bridge_conv)
# devreach-head's frame and LCM image decoders (C++ on OpenCV: built when tools/head is)
if(TARGET dr_head)
  enable_language(CXX)
  dr_fuzz_harness(head_frame LIBS dr_head MUTATIONS 3000)
endif()

if(DR_FUZZ)
  get_property(_h GLOBAL PROPERTY DR_FUZZ_HARNESSES)
  set(_t "")
  foreach(n ${_h})
    list(APPEND _t fuzz_${n})
  endforeach()
  add_custom_target(dr_fuzz DEPENDS ${_t})
  # the list tools/fuzz-soak runs
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/harnesses.txt "${_h}\n")
elseif(TARGET dr_lcmtypes AND TARGET dr_can AND TARGET dr_core)
  add_executable(fuzz_mkseeds ${_fz}/mkseeds.c ${PROJECT_SOURCE_DIR}/sim/plant.c)
  target_include_directories(fuzz_mkseeds PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_mkseeds PRIVATE dr_warnings dr_can dr_core dr_hal_inproc
                        dr_lcmtypes m)
endif()
