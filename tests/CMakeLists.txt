# Test programs are plain C (tests/testlib.h), one per source file, mirroring the tree.
add_library(dr_testlib STATIC testlib.c)
target_include_directories(dr_testlib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_testlib PRIVATE dr_warnings m)

foreach(area common firmware hal sim tools hil target fuzz faults)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
