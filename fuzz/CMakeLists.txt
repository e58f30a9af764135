# libFuzzer targets, one per reader and one for the command line (SURFDIFF_BUILD_FUZZERS=ON,
# clang only). The top-level CMakeLists instruments every library with
# -fsanitize=fuzzer-no-link,address,undefined when this option is on; here each target adds
# libFuzzer's main. Run them with scripts/fuzz.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SURFDIFF_BUILD_FUZZERS needs clang (configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
endif()

set(SURFDIFF_FUZZ_READERS pdb mmcif pqr dx dcd xtc)
foreach(name IN LISTS SURFDIFF_FUZZ_READERS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE surfdiff_nodes)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The command line: the parsers of the comparison subcommands (surface, pair, ensemble,
# devices) and their shared options; the view/plot/render/MPI subcommands are left out. The
# ensemble command can open the live viewer (--view), so fuzz_cli links surfdiff_graph_view
# (and through it surfdiff_render, OpenGL included), built here with clang like the rest.
set(SURFDIFF_FUZZ_APP_SOURCES options.cpp cmd_devices.cpp cmd_surface.cpp cmd_pair.cpp cmd_ensemble.cpp)
list(TRANSFORM SURFDIFF_FUZZ_APP_SOURCES PREPEND "${CMAKE_SOURCE_DIR}/apps/")
add_executable(fuzz_cli fuzz_cli.cpp ${SURFDIFF_FUZZ_APP_SOURCES})
target_include_directories(fuzz_cli PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(fuzz_cli PRIVATE surfdiff_graph surfdiff_graph_view CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_options(fuzz_cli PRIVATE -fsanitize=fuzzer)

add_custom_target(fuzzers DEPENDS fuzz_cli)
foreach(name IN LISTS SURFDIFF_FUZZ_READERS)
  add_dependencies(fuzzers fuzz_${name})
endforeach()
