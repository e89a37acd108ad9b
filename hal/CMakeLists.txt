# hal/: the contract headers and the ports.
add_library(dr_hal_contract INTERFACE)
target_include_directories(dr_hal_contract INTERFACE ${PROJECT_SOURCE_DIR})
