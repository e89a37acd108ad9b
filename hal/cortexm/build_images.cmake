# build_images.cmake: the host build's step that builds its nested cortex-m4 tree (see
# host.cmake). A failure there must not break the host build (the experiment builds the
# release preset, which includes this step), but must not leave stale images behind either:
# on failure the images are deleted, a loud message says so, and the target tests then fail
# (CI=true) or skip because their image is missing. The cortex-m4 preset's own build (the
# first step of `tools/devreach test`) still fails hard.
# Usage: cmake -DDIR=<nested build dir> -DJOBS=<n> -P build_images.cmake
execute_process(COMMAND ${CMAKE_COMMAND} --build ${DIR} --parallel ${JOBS} RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  file(GLOB_RECURSE _elves ${DIR}/*.elf)
  if(_elves)
    file(REMOVE ${_elves})
  endif()
  message(WARNING "cortex-m4 images FAILED to build in ${DIR} (see above); they were removed: "
                  "the target tests will fail under CI=true and skip otherwise")
endif()
