# surfdiff_opencl: the OpenCL runtime layer and the launchers beside their kernels/*.cl.
file(GLOB SURFDIFF_KERNELS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl")
file(GLOB SURFDIFF_OPENCL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(embedded "${CMAKE_CURRENT_BINARY_DIR}/embedded_kernels.cpp")
surfdiff_embed_kernels("${embedded}" ${SURFDIFF_KERNELS})

add_library(surfdiff_opencl SHARED ${SURFDIFF_OPENCL_SOURCES} "${embedded}")
add_library(surfdiff::opencl ALIAS surfdiff_opencl)
target_include_directories(surfdiff_opencl PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/surfdiff>)
target_compile_definitions(surfdiff_opencl PUBLIC CL_TARGET_OPENCL_VERSION=120)
target_link_libraries(surfdiff_opencl PUBLIC OpenCL::OpenCL)
install(FILES ${SURFDIFF_KERNELS} DESTINATION ${CMAKE_INSTALL_DATADIR}/surfdiff/kernels)
set_target_properties(surfdiff_opencl PROPERTIES EXPORT_NAME opencl OUTPUT_NAME surfdiff_opencl)
file(GLOB SURFDIFF_OPENCL_HEADERS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.hpp")
install(TARGETS surfdiff_opencl EXPORT surfdiffTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${SURFDIFF_OPENCL_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/surfdiff/opencl)
