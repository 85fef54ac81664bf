cmake_minimum_required(VERSION 3.22)
project(terron VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TERRON_NATIVE "Tune for this machine's CPU (-march=native)" ON)
option(TERRON_WITH_VTK "Build the tests that read our VTK files back with VTK's own reader (needs libvtk9-dev, which Debian's paraview package conflicts with)" ON)
option(TERRON_BUILD_TESTS "Build the test suite" ON)
option(TERRON_BUILD_BENCHMARKS "Build the benchmarks in tools/bench" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)
find_package(CGAL REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Fast, IEEE-exact arithmetic: no -ffast-math (it would hide NaN checks and
# make results depend on the compiler's reassociation). -fno-math-errno lets
# gcc vectorise sqrt. FCL exposes Eigen fixed-size types, whose alignment
# -march=native would change (docs/model.md), so static alignment is pinned to 16.
add_compile_options(-Wall -Wextra -fno-math-errno)
add_compile_definitions(EIGEN_MAX_STATIC_ALIGN_BYTES=16)
if(TERRON_NATIVE)
  add_compile_options(-march=native)
endif()

file(GLOB_RECURSE TERRON_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/src/core/*.cpp ${CMAKE_SOURCE_DIR}/src/particles/*.cpp
     ${CMAKE_SOURCE_DIR}/src/broadphase/*.cpp ${CMAKE_SOURCE_DIR}/src/contact/*.cpp
     ${CMAKE_SOURCE_DIR}/src/geometry/*.cpp ${CMAKE_SOURCE_DIR}/src/world/*.cpp
     ${CMAKE_SOURCE_DIR}/src/io/*.cpp ${CMAKE_SOURCE_DIR}/src/run/*.cpp ${CMAKE_SOURCE_DIR}/src/lab/*.cpp
     ${CMAKE_SOURCE_DIR}/src/calibrate/*.cpp ${CMAKE_SOURCE_DIR}/src/tillage/*.cpp)
add_library(terron_lib STATIC ${TERRON_LIB_SOURCES})
target_include_directories(terron_lib PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(terron_lib PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX hdf5::hdf5
                      assimp::assimp fcl CGAL::CGAL CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
target_compile_definitions(terron_lib PUBLIC TOML_EXCEPTIONS=1 TERRON_SOURCE_ROOT="${CMAKE_SOURCE_DIR}")

add_executable(terron src/app/main.cpp src/app/thread_choice.cpp)
target_link_libraries(terron PRIVATE terron_lib)

if(TERRON_BUILD_BENCHMARKS)
  add_subdirectory(tools/bench)
endif()

if(TERRON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
