# sim/: the ODE simulator (issue 5). Host code, C11, doubles; ODE 0.16 (double) and libccd.
#   dr_sim        static library: plant, arm, drivers, retina, head, scenario, world, truth, rng,
#                 bus (double <-> Q16: common/fixed_host.h)
#   dr_gaze_map   the gaze map (gaze_map.c: tuned and learned), plain C and libm: sim/head.c
#                 and the camera node tools/head use it
#   dr_sim_lcm    the simulator's records as LCM messages (lcm_conv.c: the one truth packer)
#   dr_opt        the host programs' flag scanner (opt.c: devreach-sim, devreach-experiment)
#   devreach-sim  the simulator process (sim/main.c): dr_sim on hal/linux's SocketCAN port + LCM
file(GLOB _sim_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM _sim_src ${CMAKE_CURRENT_SOURCE_DIR}/main.c ${CMAKE_CURRENT_SOURCE_DIR}/lcm_conv.c
                          ${CMAKE_CURRENT_SOURCE_DIR}/opt.c ${CMAKE_CURRENT_SOURCE_DIR}/gaze_map.c)
list(SORT _sim_src)
add_library(dr_gaze_map STATIC gaze_map.c)
target_include_directories(dr_gaze_map PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_gaze_map PUBLIC m PRIVATE dr_warnings)
add_library(dr_sim STATIC ${_sim_src})
target_include_directories(dr_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_sim PUBLIC dr_gaze_map PkgConfig::ODE PkgConfig::CCD m PRIVATE dr_warnings)
add_library(dr_opt STATIC opt.c)
target_include_directories(dr_opt PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_opt PRIVATE dr_warnings m)
add_library(dr_sim_lcm STATIC lcm_conv.c)
target_link_libraries(dr_sim_lcm PUBLIC dr_sim dr_lcmtypes PRIVATE dr_warnings)
set(DR_SIM_PLANTS_DIR ${CMAKE_CURRENT_SOURCE_DIR}/plants CACHE INTERNAL "sim/plants")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
  add_executable(devreach-sim main.c)
  target_link_libraries(devreach-sim PRIVATE dr_sim dr_sim_lcm dr_opt dr_hal_linux dr_lcmtypes PkgConfig::LCM dr_fw_lockstep
                                             dr_warnings)
endif()
