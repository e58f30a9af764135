# An example program that embeds surfdiff through its installed CMake package.
cmake_minimum_required(VERSION 3.20)
project(surfdiff_embedding_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(surfdiff 0.1 REQUIRED)
add_executable(hydrophobicity_matrix main.cpp)
target_link_libraries(hydrophobicity_matrix PRIVATE surfdiff::graph)
