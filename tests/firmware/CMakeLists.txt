# Tests of firmware/ (label unit): core.cmake for the core, can/ and app/ for those folders.
include(${CMAKE_CURRENT_SOURCE_DIR}/core.cmake OPTIONAL)
foreach(sub can app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
