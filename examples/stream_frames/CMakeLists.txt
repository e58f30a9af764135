# An example program that wires surfdiff's stage nodes into a flow graph of its own, built
# through the installed CMake package alone.
cmake_minimum_required(VERSION 3.20)
project(surfdiff_stream_frames LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(surfdiff 0.1 REQUIRED)
add_executable(stream_frames main.cpp)
target_link_libraries(stream_frames PRIVATE surfdiff::graph)
