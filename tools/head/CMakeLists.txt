# tools/head: devreach-head, the camera node on real images (issue 15, docs/head.md).
#   dr_head        library: frame decoder, HSV segmentation, log-polar retina (OpenCV, C++),
#                  the node (sim/head.c's gaze servo; its gaze map, tuned or learned, is
#                  sim/gaze_map.c's dr_gaze_map), the node on LCM (head_lcm.cpp), the ODrive
#                  pan-tilt head (C)
#   devreach-head  the program: V4L2 camera, video file, image folder or LCM images in,
#                  DEVREACH_FIXATION out, DEVREACH_GAZE obeyed; `calibrate` picks HSV thresholds
#   sim_camera     sim/render.c's pinhole images of a plant's scene on DEVREACH_IMAGE
#   bench_head     frames per second at 640x480 and fixation error against ground truth
# OpenCV is Debian's libopencv-dev (core, imgproc, imgcodecs, videoio).
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
if(NOT OpenCV_FOUND)
  message(WARNING "tools/head: OpenCV not found (apt-get install libopencv-dev): no devreach-head")
  return()
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

# dr_warnings carries C-only flags (-Wstrict-prototypes, -Wmissing-prototypes): the C++ files
# take the rest of the set.
add_library(dr_head_cxx_warnings INTERFACE)
target_compile_options(dr_head_cxx_warnings INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wmissing-declarations>
  $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes>)
if(DR_WERROR)
  target_compile_options(dr_head_cxx_warnings INTERFACE -Werror)
endif()
if(DR_SANITIZE)
  target_compile_options(dr_head_cxx_warnings INTERFACE -fsanitize=address,undefined
                         -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(dr_head_cxx_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_library(dr_head STATIC head_frame.cpp head_vision.cpp head_node.cpp head_source.cpp head_lcm.cpp
            head_odrive.c)
target_include_directories(dr_head PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(dr_head SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(dr_head PUBLIC ${OpenCV_LIBS} dr_sim dr_gaze_map dr_can dr_lcmtypes
                      PkgConfig::LCM m
                      PRIVATE dr_head_cxx_warnings)

add_executable(devreach-head devreach_head.cpp)
target_link_libraries(devreach-head PRIVATE dr_head dr_hal_linux PkgConfig::LCM
                      dr_head_cxx_warnings)

add_executable(sim_camera sim_camera.cpp)
target_link_libraries(sim_camera PRIVATE dr_head PkgConfig::LCM dr_head_cxx_warnings)

add_executable(bench_head bench_head.cpp)
target_link_libraries(bench_head PRIVATE dr_head dr_head_cxx_warnings)
