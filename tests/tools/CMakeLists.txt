# Tests of tools/: every tests/tools/*.cmake and every subfolder with a CMakeLists.txt
# (monitoring: lcm.cmake; the experiment: experiment/).
file(GLOB _parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _parts)
foreach(p ${_parts})
  include(${p})
endforeach()
file(GLOB _subs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _subs)
foreach(sub ${_subs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${sub} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
