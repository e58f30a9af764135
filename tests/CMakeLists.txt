# One test program per concept: tests/test_<concept>.cpp, linked with GoogleTest.
find_package(GTest REQUIRED)
include(GoogleTest)
set(SURFDIFF_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "The shared test data")
find_program(SURFDIFF_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

add_library(surfdiff_test_support STATIC test_support.cpp)
target_link_libraries(surfdiff_test_support PUBLIC surfdiff_graph GTest::gtest nlohmann_json::nlohmann_json)
target_compile_definitions(surfdiff_test_support PUBLIC
  SURFDIFF_SHARED_DATA="${SURFDIFF_SHARED_DATA}"
  SURFDIFF_BINARY="$<TARGET_FILE:surfdiff>"
  SURFDIFF_PYTHON3="${SURFDIFF_PYTHON3}"
  SURFDIFF_TEST_SCRATCH="${CMAKE_CURRENT_BINARY_DIR}/scratch"
  SURFDIFF_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

file(GLOB SURFDIFF_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
list(REMOVE_ITEM SURFDIFF_TESTS "${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp")
foreach(src IN LISTS SURFDIFF_TESTS)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE surfdiff_test_support GTest::gtest_main)
  add_dependencies(${name} surfdiff)
  # Labels that scripts/test-sanitized runs with tests/sanitized/keep_loaded preloaded
  # (docs/robustness.md says why): "mpi", the tests that run surfdiff-mpi under mpirun;
  # "glwindow", the viewer tests (GLFW windows on Xvfb).
  set(properties TIMEOUT 600)
  if(name STREQUAL "test_mpi")
    list(APPEND properties LABELS mpi)
  elseif(name MATCHES "^test_viewer")
    list(APPEND properties LABELS glwindow)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
endforeach()
# It reads a written .vdb file back with OpenVDB itself.
target_link_libraries(test_gaussian_density PRIVATE OpenVDB::openvdb)

# pytest files (tests/python/test_*.py), one ctest test each. test_mapped_files.py needs only the
# CLI; the others import the module, so they run where it is built (not in the sanitized build).
file(GLOB SURFDIFF_PY_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py")
foreach(src IN LISTS SURFDIFF_PY_TESTS)
  get_filename_component(name "${src}" NAME_WE)
  if(NOT SURFDIFF_BUILD_PYTHON AND NOT name STREQUAL "test_mapped_files")
    continue()
  endif()
  add_test(NAME python.${name} COMMAND ${SURFDIFF_PYTHON3} -m pytest -q -p no:cacheprovider "${src}")
  set_tests_properties(python.${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${SURFDIFF_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;SURFDIFF_BINARY=$<TARGET_FILE:surfdiff>;SURFDIFF_SHARED_DATA=${SURFDIFF_SHARED_DATA};SURFDIFF_TEST_SCRATCH=${CMAKE_CURRENT_BINARY_DIR}/scratch/python;SURFDIFF_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
endforeach()

# The sanitized run's LD_PRELOAD library (tests/sanitized/keep_loaded.c). It is built without the
# sanitizer flags: a preloaded library that needed libasan would load before it.
if(SURFDIFF_SANITIZE)
  add_library(surfdiff_keep_loaded SHARED sanitized/keep_loaded.c)
  set_property(TARGET surfdiff_keep_loaded PROPERTY COMPILE_OPTIONS -Wall -Wextra)
  set_property(TARGET surfdiff_keep_loaded PROPERTY LINK_OPTIONS "")
  target_link_libraries(surfdiff_keep_loaded PRIVATE ${CMAKE_DL_LIBS})
endif()

# The installed package and an example program that embeds surfdiff's nodes with its own.
add_test(NAME embedding_example
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/embedding_example.sh" "${CMAKE_BINARY_DIR}"
                 "${SURFDIFF_SHARED_DATA}" "${CMAKE_SOURCE_DIR}")
set_tests_properties(embedding_example PROPERTIES TIMEOUT 900)
# A program with a flow graph of its own around the stage nodes, on two PoCL devices, against the CLI.
add_test(NAME stream_frames_example
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/stream_frames_example.sh" "${CMAKE_BINARY_DIR}"
                 "${SURFDIFF_SHARED_DATA}" "${CMAKE_SOURCE_DIR}" "$<TARGET_FILE:surfdiff>")
set_tests_properties(stream_frames_example PROPERTIES TIMEOUT 300)


# The soak's CI variant (scripts/soak; the full run is too long for CI): 3 frames of the XTC, all
# pairs, two SIGKILLs and resumes, the matrices compared byte for byte with an uninterrupted run.
add_test(NAME soak_short
         COMMAND bash "${CMAKE_SOURCE_DIR}/scripts/soak" --frames 0:3:1 --kills 2 --binary "$<TARGET_FILE:surfdiff>"
                 --data "${SURFDIFF_SHARED_DATA}" "${CMAKE_CURRENT_BINARY_DIR}/scratch/soak_short")
set_tests_properties(soak_short PROPERTIES TIMEOUT 300)

# Every shipped kernel compiles for NVIDIA (PTX) and AMD (gfx90a) with the launchers' build
# options and no warning (a GPU's driver is stricter than PoCL); and the check itself rejects a
# kernel that warns.
find_program(SURFDIFF_CLANG14 NAMES clang-14)
if(SURFDIFF_CLANG14)
  add_test(NAME kernel_gpu_targets
           COMMAND "${SURFDIFF_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/kernel_gpu_targets.py"
                   "${SURFDIFF_CLANG14}" "${CMAKE_SOURCE_DIR}")
  add_test(NAME kernel_gpu_targets_rejects_warning
           COMMAND "${SURFDIFF_PYTHON3}" "${CMAKE_CURRENT_SOURCE_DIR}/kernel_gpu_targets.py"
                   "${SURFDIFF_CLANG14}" "${CMAKE_SOURCE_DIR}"
                   "${CMAKE_CURRENT_SOURCE_DIR}/kernel_gpu_targets_bad")
  set_tests_properties(kernel_gpu_targets_rejects_warning PROPERTIES PASS_REGULAR_EXPRESSION
    "FAILED: unused_variable.cl .* for nvptx64-nvidia-nvcl.*FAILED: unused_variable.cl .* for amdgcn")
endif()

# scripts/gpu-check's pack (binaries, their libraries, the ICD loader, data) and its plain
# "no OpenCL GPU" report on a machine without one.
# The pack holds release binaries and the benchmark: not in the sanitized build (no bench there,
# and its binaries need libasan), where surfdiff's own code is covered by every other test.
if(SURFDIFF_BUILD_BENCH AND NOT SURFDIFF_SANITIZE)
  add_test(NAME gpu_check_pack
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/gpu_check.sh" "${CMAKE_BINARY_DIR}" "${CMAKE_SOURCE_DIR}")
  set_tests_properties(gpu_check_pack PROPERTIES TIMEOUT 300)
endif()

# No function in graph/ or opencl/ longer than 60 lines (issue 19: OpenVDB's short public
# functions, the work in named helpers); and the check itself finds a long one.
add_test(NAME function_lengths
         COMMAND "${SURFDIFF_PYTHON3}" "${CMAKE_SOURCE_DIR}/scripts/function-lengths" "${CMAKE_SOURCE_DIR}")
add_test(NAME function_lengths_rejects_long
         COMMAND "${SURFDIFF_PYTHON3}" "${CMAKE_SOURCE_DIR}/scripts/function-lengths"
                 "${CMAKE_CURRENT_SOURCE_DIR}/function_lengths_bad")
set_tests_properties(function_lengths_rejects_long PROPERTIES PASS_REGULAR_EXPRESSION
  "graph/long.cpp:6: too_long is 61 lines \\(limit 60\\)\nfunction-lengths: 4 functions in graph, opencl; 1 over 60 lines")
