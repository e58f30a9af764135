# surfdiff_graph: chains of nodes (the pair comparison) and their scheduling on the TBB flow graph.
file(GLOB SURFDIFF_GRAPH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
# The MPI driver is its own library (surfdiff_graph_mpi, below): the main binary needs no MPI.
list(REMOVE_ITEM SURFDIFF_GRAPH_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/mpi_ensemble.cpp")
# The viewer node links OpenGL code (surfdiff_render): its own library, surfdiff_graph_view, below.
list(REMOVE_ITEM SURFDIFF_GRAPH_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/viewer_node.cpp")
add_library(surfdiff_graph SHARED ${SURFDIFF_GRAPH_SOURCES})
add_library(surfdiff::graph ALIAS surfdiff_graph)
target_include_directories(surfdiff_graph PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/surfdiff>)
target_link_libraries(surfdiff_graph PUBLIC surfdiff_nodes TBB::tbb nlohmann_json::nlohmann_json)
set_target_properties(surfdiff_graph PROPERTIES EXPORT_NAME graph OUTPUT_NAME surfdiff_graph)
file(GLOB SURFDIFF_GRAPH_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
list(REMOVE_ITEM SURFDIFF_GRAPH_HEADERS "${CMAKE_CURRENT_SOURCE_DIR}/viewer_node.hpp")
install(TARGETS surfdiff_graph EXPORT surfdiffTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${SURFDIFF_GRAPH_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/surfdiff/graph)

# surfdiff_graph_mpi: the ensemble across MPI ranks (graph/mpi_ensemble.hpp), when MPI is found.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  add_library(surfdiff_graph_mpi SHARED mpi_ensemble.cpp)
  add_library(surfdiff::graph_mpi ALIAS surfdiff_graph_mpi)
  target_link_libraries(surfdiff_graph_mpi PUBLIC surfdiff_graph PRIVATE MPI::MPI_CXX)
  set_target_properties(surfdiff_graph_mpi PROPERTIES EXPORT_NAME graph_mpi OUTPUT_NAME surfdiff_graph_mpi)
  install(TARGETS surfdiff_graph_mpi EXPORT surfdiffTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endif()

# surfdiff_graph_view: the live viewer as a flow-graph node (graph/viewer_node.hpp), linking the
# graph and the renderer; not installed, so the installed package stays free of OpenGL.
add_library(surfdiff_graph_view STATIC viewer_node.cpp)
target_link_libraries(surfdiff_graph_view PUBLIC surfdiff_graph surfdiff_render)
# tests/test_viewer_live*.cpp attach the node to graphs of their own.
function(surfdiff_link_graph_view_tests)
  file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/test_viewer_live*.cpp")
  foreach(src IN LISTS tests)
    get_filename_component(name "${src}" NAME_WE)
    if(TARGET ${name})
      target_link_libraries(${name} PRIVATE surfdiff_graph_view)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL surfdiff_link_graph_view_tests)
