# surfdiff_nodes: the steps of SPEC.md as plain functions with options.
file(GLOB SURFDIFF_NODE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(surfdiff_nodes STATIC ${SURFDIFF_NODE_SOURCES})
add_library(surfdiff::nodes ALIAS surfdiff_nodes)
target_include_directories(surfdiff_nodes PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/surfdiff>)
target_link_libraries(surfdiff_nodes
  PUBLIC surfdiff_opencl Eigen3::Eigen
  PRIVATE surfdiff_gemmi OpenVDB::openvdb Boost::iostreams TBB::tbb ZLIB::ZLIB Threads::Threads)
# gemmi's writer warns about stb_sprintf in every TU that includes it.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/structure.cpp PROPERTIES COMPILE_OPTIONS "-Wno-cpp")
