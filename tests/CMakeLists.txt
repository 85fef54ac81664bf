find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per test file: tests/test_<topic>.cpp. ctest -j$(nproc) runs
# one test per core, so each runs on one OpenMP thread unless it asks for more
# (omp_set_num_threads): threads on top of busy cores wait at every barrier
# (measured: a 2,500-grain tillage pass took 70 s beside another test, against
# 12 s on one thread).
set(TERRON_TEST_ENV "OMP_NUM_THREADS=1")
file(GLOB TERRON_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${TERRON_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE terron_lib GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE TERRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             TERRON_BINARY="$<TARGET_FILE:terron>")
  add_dependencies(${name} terron)
  # The shared-machine guard times runs beside a busy process of its own: it must run alone.
  set(serial FALSE)
  if(name STREQUAL "test_shared_machine")
    set(serial TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL ${serial}
                       ENVIRONMENT ${TERRON_TEST_ENV})
endforeach()

# Tests that read our VTK XML back with VTK's own reader (an independent parser).
if(TERRON_WITH_VTK)
  find_package(VTK QUIET COMPONENTS CommonCore CommonDataModel IOXML)
  if(NOT VTK_FOUND)
    message(STATUS "VTK not found: the VTK read-back tests are skipped (is paraview installed?)")
    set(TERRON_WITH_VTK OFF)
  endif()
endif()
if(TERRON_WITH_VTK)
  file(GLOB TERRON_VTK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vtk/test_*.cpp)
  foreach(src ${TERRON_VTK_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE terron_lib GTest::gtest_main VTK::CommonCore
                                          VTK::CommonDataModel VTK::IOXML)
    target_compile_definitions(${name} PRIVATE TERRON_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               TERRON_BINARY="$<TARGET_FILE:terron>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT
                       ${TERRON_TEST_ENV})
  endforeach()
endif()
