find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file: tests/test_<topic>.cpp. ctest -j$(nproc) runs
# one test per core, so each runs on one OpenMP thread unless it asks for more
# (omp_set_num_threads): threads on top of busy cores wait at every barrier
# (measured: a 2,500-grain tillage pass took 70 s beside another test, against
# 12 s on one thread).
set(TERRON_TEST_ENV "OMP_NUM_THREADS=1")
# A test that calls GTEST_SKIP() << "why" exits 0: without this ctest would
# count it as passed. (GoogleTest.cmake sets the same in recent CMake.)
set(TERRON_SKIPPED_REGEX "\\[  SKIPPED \\]")
# Eigen's AVX-512 matrix product (the independent least squares of the fit tests) trips
# GCC 12's -Wmaybe-uninitialized inside GCC's own intrinsics header (a known false positive:
# _mm512_undefined_pd is uninitialised on purpose); it is not our code's warning.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_calibration_fits.cpp PROPERTIES
                            COMPILE_OPTIONS -Wno-maybe-uninitialized)
# What each test links (README.md: which src/ folder each test covers): every
# layer (terron_lib) unless listed here with the one layer its includes reach.
set(TERRON_ENGINE_TESTS test_contact_law test_bond_softening test_law_lanes test_core test_energy test_mesh_contact test_mesh_load
    test_mesh_search test_motion test_neighbour_list test_particles test_stability
    test_tillage_meshes test_tool_contact test_thread_probe)
set(TERRON_RUN_TESTS test_run)
set(TERRON_LAB_TESTS test_lab)
set(TERRON_CALIBRATE_TESTS test_calibration_fits test_sweep_routes test_grid_from_target)
set(TERRON_TILLAGE_TESTS test_soil_wedge test_mean_over_beds test_draft_profile test_failure_zone)
# The layering check reads the sources as text: it links no layer.
set(TERRON_SOURCE_ONLY_TESTS test_layering)
# Tests that write or damage HDF5 files themselves (the library keeps HDF5 private).
set(TERRON_HDF5_TESTS test_checkpoint test_checkpoint_compat test_hostile_input)
file(GLOB TERRON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${TERRON_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  set(layer terron_lib)
  foreach(candidate ENGINE RUN LAB CALIBRATE TILLAGE)
    if(name IN_LIST TERRON_${candidate}_TESTS)
      string(TOLOWER "terron_${candidate}" layer)
    endif()
  endforeach()
  if(name IN_LIST TERRON_SOURCE_ONLY_TESTS)
    set(layer "")
  endif()
  target_link_libraries(${name} PRIVATE ${layer} GTest::gtest_main)
  if(name IN_LIST TERRON_HDF5_TESTS)
    target_link_libraries(${name} PRIVATE hdf5::hdf5)
  endif()
  target_compile_definitions(${name} PRIVATE TERRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             TERRON_BINARY="$<TARGET_FILE:terron>")
  add_dependencies(${name} terron)
  # The MPI test starts the CLI under mpirun when terron was built with MPI.
  if(name STREQUAL "test_mpi_calibrate" AND MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
    target_compile_definitions(${name} PRIVATE TERRON_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  # The shared-machine guard times runs beside a busy process of its own: it must run alone.
  set(serial FALSE)
  if(name STREQUAL "test_shared_machine")
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL ${serial}
                       ENVIRONMENT ${TERRON_TEST_ENV} SKIP_REGULAR_EXPRESSION
                       ${TERRON_SKIPPED_REGEX})
endforeach()

# The lane law at the other width: built for eight lanes where the compiler targets
# AVX-512 (contact/law_batch.hpp), test_law_lanes runs again built without it, on
# four lanes, so that both widths are checked against the scalar law on one machine.
include(CheckCXXSourceCompiles)
if(TERRON_NATIVE)
  set(CMAKE_REQUIRED_FLAGS -march=native)
endif()
check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}"
                          TERRON_TARGETS_AVX512)
unset(CMAKE_REQUIRED_FLAGS)
if(TERRON_TARGETS_AVX512)
  add_executable(test_law_lanes_four ${CMAKE_CURRENT_SOURCE_DIR}/test_law_lanes.cpp)
  target_compile_options(test_law_lanes_four PRIVATE -mno-avx512f)
  target_link_libraries(test_law_lanes_four PRIVATE terron_engine GTest::gtest_main)
  gtest_discover_tests(test_law_lanes_four TEST_PREFIX FourLanes. DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 ENVIRONMENT ${TERRON_TEST_ENV})
endif()

# Tests that read our VTK XML back with VTK's own reader (an independent parser).
# Without VTK they are not built, and one placeholder test says so: ctest lists
# it as skipped (with the reason in its name and output) rather than the tests
# vanishing from the count.
set(TERRON_VTK_MISSING "")
if(TERRON_WITH_VTK)
  find_package(VTK QUIET COMPONENTS CommonCore CommonDataModel IOXML)
  if(NOT VTK_FOUND)
    set(TERRON_VTK_MISSING "VtkNotFound")
    set(TERRON_VTK_WHY "VTK 9 (CommonCore, CommonDataModel, IOXML) was not found: install libvtk9-dev (Debian's paraview package conflicts with it)")
  endif()
else()
  set(TERRON_VTK_MISSING "TerronWithVtkOff")
  set(TERRON_VTK_WHY "configured with -DTERRON_WITH_VTK=OFF")
endif()
if(TERRON_VTK_MISSING)
  message(STATUS "The VTK read-back tests are skipped: ${TERRON_VTK_WHY}")
  set(placeholder VtkReadBack.NotBuilt_${TERRON_VTK_MISSING})
  add_test(NAME ${placeholder} COMMAND ${CMAKE_COMMAND} -E echo
                                      "[  SKIPPED ] the VTK read-back tests: ${TERRON_VTK_WHY}")
  set_tests_properties(${placeholder} PROPERTIES SKIP_REGULAR_EXPRESSION ${TERRON_SKIPPED_REGEX})
else()
  file(GLOB TERRON_VTK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk/test_*.cpp)
  foreach(src ${TERRON_VTK_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE terron_lib GTest::gtest_main VTK::CommonCore
                                          VTK::CommonDataModel VTK::IOXML)
    target_compile_definitions(${name} PRIVATE TERRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               TERRON_BINARY="$<TARGET_FILE:terron>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT
                         ${TERRON_TEST_ENV} SKIP_REGULAR_EXPRESSION ${TERRON_SKIPPED_REGEX})
  endforeach()
endif()
