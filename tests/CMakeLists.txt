add_subdirectory(core)
add_subdirectory(sfa)
add_subdirectory(simgarden)
add_subdirectory(tools)
