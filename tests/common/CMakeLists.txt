# Tests of common/ (label unit): the fixed-point vocabulary every layer shares.
dr_add_test(NAME test_common_fixed SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_fixed.c
            LABELS unit LIBS m TIMEOUT 60)
