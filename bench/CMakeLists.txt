# Benchmarks (not tests): the paper's Table 1, GVF throughput, ensemble throughput.
# Run: build/bench/surfdiff_bench --json bench.json
file(GLOB SURFDIFF_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
list(REMOVE_ITEM SURFDIFF_BENCH_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/itk_gvf.cpp")
set(SURFDIFF_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared test data")
add_executable(surfdiff_bench ${SURFDIFF_BENCH_SOURCES})
target_include_directories(surfdiff_bench PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(surfdiff_bench PRIVATE surfdiff_graph nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(surfdiff_bench PRIVATE SURFDIFF_SHARED_DATA="${SURFDIFF_SHARED_DATA}")

# ITK's GradientVectorFlowImageFilter for comparison (Debian libinsighttoolkit5-dev), optional.
find_package(ITK QUIET COMPONENTS ITKCommon ITKImageGradient ITKImageFeature)
if(ITK_FOUND)
  include(${ITK_USE_FILE})
  add_executable(surfdiff_bench_itk itk_gvf.cpp)
  target_link_libraries(surfdiff_bench_itk PRIVATE ${ITK_LIBRARIES})
  target_compile_options(surfdiff_bench_itk PRIVATE -Wno-deprecated-copy -Wno-unused-parameter)
  add_dependencies(surfdiff_bench surfdiff_bench_itk)
  target_compile_definitions(surfdiff_bench PRIVATE SURFDIFF_BENCH_ITK="$<TARGET_FILE:surfdiff_bench_itk>")
else()
  message(STATUS "ITK not found: surfdiff_bench runs without the ITK comparison (scripts/setup installs it)")
endif()
