file(GLOB SURFDIFF_APP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM SURFDIFF_APP_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/surfdiff_mpi.cpp")
add_executable(surfdiff ${SURFDIFF_APP_SOURCES})
target_include_directories(surfdiff PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(surfdiff PRIVATE surfdiff_graph surfdiff_graph_view surfdiff_render CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS surfdiff RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# surfdiff-mpi: the ensemble across MPI ranks (mpirun -np K surfdiff-mpi ...), when MPI is found.
find_package(MPI COMPONENTS CXX)
if(TARGET surfdiff_graph_mpi AND MPI_CXX_FOUND)
  add_executable(surfdiff-mpi surfdiff_mpi.cpp options.cpp)
  target_include_directories(surfdiff-mpi PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(surfdiff-mpi PRIVATE surfdiff_graph_mpi surfdiff_graph CLI11::CLI11 MPI::MPI_CXX)
  install(TARGETS surfdiff-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # The tests depend on surfdiff; building it also builds surfdiff-mpi (tests/test_mpi runs it).
  add_dependencies(surfdiff surfdiff-mpi)
endif()
