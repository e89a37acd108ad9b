# Tests of tools/head (devreach-head, issue 15): C++ programs on tests/testlib.h. The fuzz
# harness of its frame and LCM image decoders is tests/fuzz/fuzz_head_frame.c (registered in
# tests/fuzz/CMakeLists.txt like every other harness).
if(NOT TARGET dr_head)
  return()
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# dr_head_test(<name> LABELS <labels> [TIMEOUT s]): tests/tools/head/<name>.cpp
function(dr_head_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "LABELS;SOURCES" ${ARGN})
  add_executable(${name} ${name}.cpp ${T_SOURCES})
  target_link_libraries(${name} PRIVATE dr_head dr_testlib dr_head_cxx_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

dr_head_test(test_head_frame LABELS unit)
dr_head_test(test_head_vision LABELS unit sim)
dr_head_test(test_head_node LABELS sim)
dr_head_test(test_head_odrive LABELS unit sim)
dr_head_test(test_head_source LABELS unit)

# The seed writer of the harness (not a test): mkseeds_head tests/fuzz/corpus/head_frame
add_executable(mkseeds_head mkseeds_head.cpp)
target_link_libraries(mkseeds_head PRIVATE dr_head dr_head_cxx_warnings)
target_include_directories(mkseeds_head PRIVATE ${PROJECT_SOURCE_DIR})

# tests/sim/test_render.c (sim/render.c, plain C, label sim) is registered here to keep
# tests/sim/CMakeLists.txt untouched; its line there would be
#   dr_add_test(NAME test_sim_render SOURCES test_render.c LABELS sim LIBS dr_sim TIMEOUT 60)
if(NOT TARGET test_sim_render)
  dr_add_test(NAME test_sim_render SOURCES ${PROJECT_SOURCE_DIR}/tests/sim/test_render.c
              LABELS sim LIBS dr_sim TIMEOUT 60)
endif()

# devreach-head and sim_camera as two processes over LCM (label lcm)
add_test(NAME test_head_lcm COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_head_lcm.sh
         $<TARGET_FILE:devreach-head> $<TARGET_FILE:sim_camera>)
set_tests_properties(test_head_lcm PROPERTIES LABELS lcm TIMEOUT 400)
