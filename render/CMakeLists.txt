# surfdiff_render: pictures of the results (SPEC §11): off-screen PNGs through OSMesa, the matrix
# plot, and the GLFW + Dear ImGui viewer. All GL calls go through the GlApi table (gl_api.hpp),
# loaded from OSMesaGetProcAddress or glfwGetProcAddress, so OSMesa's exported gl* symbols never
# shadow the window system's driver in the one binary that links both.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(glfw3 CONFIG REQUIRED)
# OSMesa is opened on the first off-screen context (render/offscreen.cpp), not linked: linked, it
# and the LLVM behind it would be loaded by every run of surfdiff. Its SONAME, read here, is the
# name dlopen asks for (the runtime package has no unversioned libOSMesa.so).
find_library(SURFDIFF_OSMESA_PATH NAMES ${OSMESA_LIBRARIES} HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
set(SURFDIFF_OSMESA_SONAME "")
find_program(SURFDIFF_OBJDUMP NAMES objdump)
if(SURFDIFF_OBJDUMP)
  execute_process(COMMAND ${SURFDIFF_OBJDUMP} -p ${SURFDIFF_OSMESA_PATH} OUTPUT_VARIABLE osmesa_headers ERROR_QUIET)
  string(REGEX MATCH "SONAME +([^ \n]+)" _ "${osmesa_headers}")
  set(SURFDIFF_OSMESA_SONAME "${CMAKE_MATCH_1}")
endif()
if(SURFDIFF_OSMESA_SONAME STREQUAL "")
  get_filename_component(SURFDIFF_OSMESA_SONAME "${SURFDIFF_OSMESA_PATH}" NAME)
endif()
message(STATUS "OSMesa, opened when rendering: ${SURFDIFF_OSMESA_SONAME}")

file(GLOB SURFDIFF_RENDER_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(surfdiff_render STATIC ${SURFDIFF_RENDER_SOURCES})
add_library(surfdiff::render ALIAS surfdiff_render)
target_include_directories(surfdiff_render PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/surfdiff>)
target_compile_definitions(surfdiff_render PRIVATE GLFW_INCLUDE_NONE SURFDIFF_OSMESA_LIBRARY="${SURFDIFF_OSMESA_SONAME}")
target_include_directories(surfdiff_render SYSTEM PRIVATE ${OSMESA_INCLUDE_DIRS})
target_link_libraries(surfdiff_render
  PUBLIC surfdiff_nodes
  PRIVATE PNG::PNG PkgConfig::STB PkgConfig::IMGUI glfw nlohmann_json::nlohmann_json
          ${CMAKE_DL_LIBS})

# The render tests (tests/test_render*.cpp, test_matrix_plot*.cpp, test_viewer*.cpp) and
# test_similarity.cpp, test_descriptor_table.cpp (clustering, plot units) call this
# library directly. tests/ is configured after this directory, so they are linked once the whole
# project has been read.
function(surfdiff_link_render_tests)
  file(GLOB tests CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/tests/test_render*.cpp"
       "${CMAKE_SOURCE_DIR}/tests/test_matrix_plot*.cpp" "${CMAKE_SOURCE_DIR}/tests/test_viewer*.cpp"
       "${CMAKE_SOURCE_DIR}/tests/test_similarity.cpp" "${CMAKE_SOURCE_DIR}/tests/test_descriptor_table.cpp")
  foreach(src IN LISTS tests)
    get_filename_component(name "${src}" NAME_WE)
    if(TARGET ${name})
      target_link_libraries(${name} PRIVATE surfdiff_render)
    endif()
  endforeach()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL surfdiff_link_render_tests)
