# Toolchain file: Cortex-M4 (Thumb-2), bare metal, newlib-nano.
# Soft-float ABI on purpose: firmware/ is fixed-point, and the build checks that no
# __aeabi_f*/__aeabi_d* helper is ever referenced (see firmware/CMakeLists.txt).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

find_program(CMAKE_C_COMPILER arm-none-eabi-gcc REQUIRED)
find_program(CMAKE_ASM_COMPILER arm-none-eabi-gcc REQUIRED)
find_program(CMAKE_OBJCOPY arm-none-eabi-objcopy REQUIRED)
find_program(CMAKE_SIZE arm-none-eabi-size REQUIRED)
find_program(CMAKE_NM arm-none-eabi-nm REQUIRED)

set(DR_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft")
set(CMAKE_C_FLAGS_INIT "${DR_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${DR_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${DR_CPU_FLAGS} -Wl,--gc-sections --specs=nano.specs")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(DR_TARGET_CORTEXM ON)

# Optimisation of every Cortex-M4 image and library (target engineer's choice; override with
# -DDR_CM_OPT=-Os or -O3). The cortex-m4 preset builds MinSizeRel, but -Os refuses the inlining
# the control tick needs: tools/bench's bench_target measured (2026-12-12) the worst control
# tick at 2060 instructions with -Os, 1919 with -O2, 1694 with -O3 (budget 2,000), and the
# board image's flash at 27.8, 30.3 and 38.9 KB (budget 48 KB). -O2 meets both. Set as normal
# variables so that an existing build folder picks it up too (they shadow the cached -Os).
set(DR_CM_OPT "-O2" CACHE STRING "optimisation flag of the Cortex-M4 build (-Os, -O2, -O3)")
set(CMAKE_C_FLAGS_MINSIZEREL "${DR_CM_OPT} -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE "${DR_CM_OPT} -DNDEBUG")
set(CMAKE_C_FLAGS_MINSIZEREL_INIT "${DR_CM_OPT} -DNDEBUG")
set(CMAKE_C_FLAGS_RELEASE_INIT "${DR_CM_OPT} -DNDEBUG")
