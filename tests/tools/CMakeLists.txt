# Tests of tools/ (label lcm): lcm-spy launcher, the Java decoding path, lcm-logger/lcm-logplayer
# recipes, the plots from logs, candecode. The drivers are Python (the tools they test are Python,
# Java and shell); the fixture publisher is C and links the generated dr_lcmtypes.
add_executable(lcm_fixture_pub lcm_fixture_pub.c)
target_link_libraries(lcm_fixture_pub PRIVATE dr_warnings dr_lcmtypes m)
