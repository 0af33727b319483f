# Observers and reports that run after (or beside) the real-time path.
add_library(hilsim_report src/trace_recorder.cpp src/run_report.cpp src/run_folder.cpp)
target_include_directories(hilsim_report PUBLIC include)
target_link_libraries(hilsim_report PUBLIC hilsim_config hilsim_host nlohmann_json::nlohmann_json PRIVATE hilsim_warnings)
