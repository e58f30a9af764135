cmake_minimum_required(VERSION 3.20)
project(surfdiff VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SURFDIFF_BUILD_TESTS "Build the test suite" ON)
option(SURFDIFF_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SURFDIFF_TSAN "Build with ThreadSanitizer (scripts/test-tsan: the multi-device tests)" OFF)
option(SURFDIFF_BUILD_BENCH "Build the benchmarks (bench/)" ON)
option(SURFDIFF_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; instruments every library)" OFF)
# The Python module (python/): ON when pybind11 and the Python headers are found. The sanitized
# build turns it off (an ASan extension does not load into an uninstrumented python3).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, whose packages (numpy, MDAnalysis) the tests use
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND AND Python3_FOUND AND NOT SURFDIFF_SANITIZE AND NOT SURFDIFF_TSAN AND NOT SURFDIFF_BUILD_FUZZERS)
  set(SURFDIFF_PYTHON_DEFAULT ON)
else()
  set(SURFDIFF_PYTHON_DEFAULT OFF)
endif()
option(SURFDIFF_BUILD_PYTHON "Build the Python module surfdiff (pybind11)" ${SURFDIFF_PYTHON_DEFAULT})

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# Libraries are shared so that an embedding program links only surfdiff's public dependencies;
# the binaries find them in the build tree and, once installed, in the install prefix.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_BUILD_RPATH_USE_ORIGIN ON)
add_compile_options(-Wall -Wextra -Wno-maybe-uninitialized)
if(SURFDIFF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SURFDIFF_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(SURFDIFF_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -Wno-unknown-warning-option)
  add_link_options(-fsanitize=address,undefined)
endif()

# TBB's own config must be found before Debian's FindOpenVDB.cmake directory is on the
# module path: that directory also holds a FindTBB.cmake that would shadow it.
find_package(TBB CONFIG REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake" "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
find_package(Boost REQUIRED COMPONENTS iostreams)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# gemmi is header-only in Debian and ships no CMake config.
find_path(GEMMI_INCLUDE_DIR gemmi/pdb.hpp REQUIRED)
add_library(surfdiff_gemmi INTERFACE)
target_include_directories(surfdiff_gemmi SYSTEM INTERFACE ${GEMMI_INCLUDE_DIR})
target_link_libraries(surfdiff_gemmi INTERFACE ZLIB::ZLIB)

include(EmbedKernels)

add_subdirectory(opencl)
add_subdirectory(nodes)
add_subdirectory(graph)
add_subdirectory(render)
add_subdirectory(apps)
if(SURFDIFF_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SURFDIFF_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The installed CMake package: find_package(surfdiff) gives surfdiff::opencl, ::nodes, ::graph.
install(EXPORT surfdiffTargets NAMESPACE surfdiff:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surfdiff)
configure_package_config_file(cmake/surfdiffConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/surfdiffConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surfdiff)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/surfdiffConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/surfdiffConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/surfdiffConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/surfdiff)

if(SURFDIFF_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(SURFDIFF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
