# hal/inproc: the in-process port (library dr_hal_inproc), see inproc.h.
add_library(dr_hal_inproc STATIC can_bus.c clock_sim.c storage_mem.c fixq.c tlmq.c log_buf.c)
target_include_directories(dr_hal_inproc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_hal_inproc PUBLIC dr_hal_contract PRIVATE dr_warnings)
