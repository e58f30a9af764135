# surfdiff_embed_kernels(TARGET OUT_CPP FILES...): turns OpenCL .cl files into one C++ source
# that registers each file's text under its base name, so the binary needs no files at run time.
function(surfdiff_embed_kernels out_cpp)
  set(deps)
  foreach(f IN LISTS ARGN)
    list(APPEND deps "${f}")
  endforeach()
  add_custom_command(
    OUTPUT "${out_cpp}"
    COMMAND ${CMAKE_COMMAND} -DOUT=${out_cpp} "-DFILES=${deps}" -P "${CMAKE_SOURCE_DIR}/cmake/embed_kernels_script.cmake"
    DEPENDS ${deps} "${CMAKE_SOURCE_DIR}/cmake/embed_kernels_script.cmake"
    COMMENT "Embedding OpenCL kernels"
    VERBATIM)
endfunction()
