# The host check: what the machine does for (or against) real time.
add_library(hilsim_host src/host_check.cpp)
target_include_directories(hilsim_host PUBLIC include)
target_link_libraries(hilsim_host PUBLIC nlohmann_json::nlohmann_json PRIVATE hilsim_warnings)
