# Tests of sim/ (label sim; the ones without ODE also unit). One program per source file of
# sim/ (test_conv.c: conv.c and lcm_conv.c, the conversions).
set(_plants ${PROJECT_SOURCE_DIR}/sim/plants)
dr_add_test(NAME test_sim_plant SOURCES test_plant.c LABELS sim LIBS dr_sim
            ARGS ${_plants}/default.ini TIMEOUT 30)
dr_add_test(NAME test_sim_rng SOURCES test_rng.c LABELS sim unit LIBS dr_sim TIMEOUT 30)
dr_add_test(NAME test_sim_bus SOURCES test_bus.c LABELS sim unit LIBS dr_sim TIMEOUT 30)
dr_add_test(NAME test_sim_scenario SOURCES test_scenario.c LABELS sim unit LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_truth SOURCES test_truth.c LABELS sim unit LIBS dr_sim TIMEOUT 30)
dr_add_test(NAME test_sim_conv SOURCES test_conv.c LABELS sim unit LIBS dr_sim dr_sim_lcm
            TIMEOUT 30)
dr_add_test(NAME test_sim_opt SOURCES test_opt.c LABELS sim unit LIBS dr_opt TIMEOUT 30)
dr_add_test(NAME test_sim_arm SOURCES test_arm.c LABELS sim LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_contact SOURCES test_contact.c LABELS sim unit LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_shape SOURCES test_shape.c LABELS sim unit LIBS dr_sim TIMEOUT 30)
if(TARGET dr_can)
  dr_add_test(NAME test_sim_drivers SOURCES test_drivers.c LABELS sim LIBS dr_sim dr_can
              TIMEOUT 30)
endif()
dr_add_test(NAME test_sim_retina SOURCES test_retina.c LABELS sim LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_retina_analytic SOURCES test_retina_analytic.c LABELS sim LIBS dr_sim
            TIMEOUT 60)
dr_add_test(NAME test_sim_gaze_map SOURCES test_gaze_map.c LABELS sim unit LIBS dr_gaze_map
            TIMEOUT 30)
dr_add_test(NAME test_sim_head SOURCES test_head.c LABELS sim LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_head_drv SOURCES test_head_drv.c LABELS sim LIBS dr_sim TIMEOUT 60)
dr_add_test(NAME test_sim_world SOURCES test_world.c scripted_fw.c LABELS sim LIBS dr_sim TIMEOUT 60)
if(TARGET dr_hal_inproc)
  target_link_libraries(test_sim_world PRIVATE dr_hal_inproc)
  target_compile_definitions(test_sim_world PRIVATE SIM_TEST_HAL_INPROC=1)
endif()

# sim_lcm_probe: devreach-sim's LCM side for the hil case tests/hil/cases/sim_vcan.sh (no test).
add_executable(sim_lcm_probe sim_lcm_probe.c)
target_link_libraries(sim_lcm_probe PRIVATE dr_sim dr_lcmtypes PkgConfig::LCM dr_warnings)
