# Tests of hal/ ports: inproc/ (unit), linux/ (unit and lcm).
foreach(sub inproc linux template)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
