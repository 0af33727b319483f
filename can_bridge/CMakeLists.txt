# SocketCAN I/O and the DBC-driven mapping of frames to partition ports.
add_library(hilsim_can_bridge src/socketcan.cpp)
target_include_directories(hilsim_can_bridge PUBLIC include)
target_link_libraries(hilsim_can_bridge PRIVATE hilsim_warnings)
