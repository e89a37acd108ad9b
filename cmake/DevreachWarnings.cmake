# dr_warnings: the warning set every project target links (INTERFACE).
add_library(dr_warnings INTERFACE)
target_compile_options(dr_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
if(DR_WERROR)
  target_compile_options(dr_warnings INTERFACE -Werror)
endif()
if(DR_SANITIZE)
  target_compile_options(dr_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                                               -fno-omit-frame-pointer)
  target_link_options(dr_warnings INTERFACE -fsanitize=address,undefined)
endif()
