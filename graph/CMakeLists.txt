# surfdiff_graph: chains of nodes (the pair comparison) and their scheduling on the TBB flow graph.
file(GLOB SURFDIFF_GRAPH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(surfdiff_graph STATIC ${SURFDIFF_GRAPH_SOURCES})
add_library(surfdiff::graph ALIAS surfdiff_graph)
target_include_directories(surfdiff_graph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/surfdiff>)
target_link_libraries(surfdiff_graph PUBLIC surfdiff_nodes TBB::tbb PRIVATE nlohmann_json::nlohmann_json)
