# tools/: LCM types, DBC, the executables (fw, sim front-ends live in their folders), the
# experiment, benchmarks, monitoring tools. Every subfolder with a CMakeLists.txt is built.
file(GLOB _subs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _subs)
# lcmtypes first: others link its generated C library.
list(REMOVE_ITEM _subs lcmtypes)
list(PREPEND _subs lcmtypes)
foreach(sub ${_subs})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${sub} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
