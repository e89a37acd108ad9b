# hal/linux: the Linux port (library dr_hal_linux), see linux.h.
add_library(dr_hal_linux STATIC can_socketcan.c clock_posix.c lcm_port.c storage_file.c
                                log_stderr.c)
target_include_directories(dr_hal_linux PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(dr_hal_linux PRIVATE _GNU_SOURCE)
target_link_libraries(dr_hal_linux PUBLIC dr_hal_contract dr_lcmtypes PkgConfig::LCM m
                      PRIVATE dr_warnings)
