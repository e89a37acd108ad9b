# Benchmarks (not tests): each tools/bench/*.cmake adds its bench_* executables. Build them with
# the release preset and run them by hand: they print their figures.
file(GLOB _parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT _parts)
foreach(p ${_parts})
  include(${p})
endforeach()
