# hal/template: the documented porting template, compiled (library dr_hal_template) and tested
# (tests/hal/template) so that it stays a valid port.
add_library(dr_hal_template STATIC port_template.c)
target_include_directories(dr_hal_template PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dr_hal_template PUBLIC dr_hal_contract PRIVATE dr_warnings)
