# The ROS-free core, its gtest units, the batch racer and the fuzz targets, built with
# AddressSanitizer + UndefinedBehaviorSanitizer (-fno-sanitize-recover: the first finding aborts).
# With clang, the core is also instrumented for libFuzzer and test/fuzz/fuzz_*.cpp are built.
# Driven by scripts/sanitize.sh (scripts/test.sh --sanitize); not part of the catkin build.
cmake_minimum_required(VERSION 3.16)  # target_precompile_headers
project(drone_racing_sanitize CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)

set(SAN -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
# Line tables only (file:line in every report, not full debug info): the core's archive shrinks from
# ~200 MB and the build takes minutes less.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_compile_options(-O1 -gline-tables-only ${SAN})
else()
  add_compile_options(-O1 -g1 ${SAN})
endif()
add_link_options(${SAN})
set(FUZZ OFF)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(FUZZ ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(GTest REQUIRED)

file(GLOB CORE_SOURCES ${ROOT}/src/core/*/*.cpp)
add_library(dr_core STATIC ${CORE_SOURCES})
target_include_directories(dr_core PUBLIC ${ROOT}/src/core)
target_compile_definitions(dr_core PUBLIC DR_SOURCE_DIR="${ROOT}")
target_link_libraries(dr_core PUBLIC Eigen3::Eigen yaml-cpp ${OpenCV_LIBS} Ceres::ceres)
# Eigen and yaml-cpp parsed once, not in each of the ~60 translation units (the build is most of the stage).
target_precompile_headers(dr_core PRIVATE <Eigen/Dense> <Eigen/Geometry> <yaml-cpp/yaml.h> <vector> <string> <cmath>)

foreach(m common dynamics sim planning control perception estimation race)
  file(GLOB tsrcs ${ROOT}/test/core/${m}/*.cpp)
  if(tsrcs)
    add_executable(test_${m} ${tsrcs})
    target_include_directories(test_${m} PRIVATE ${ROOT}/test/core/sim)
    target_link_libraries(test_${m} dr_core GTest::gtest GTest::gtest_main)
    target_precompile_headers(test_${m} REUSE_FROM dr_core)
  endif()
endforeach()

add_executable(batch_racer ${ROOT}/src/tools/batch_racer.cpp)
target_link_libraries(batch_racer dr_core)
target_precompile_headers(batch_racer REUSE_FROM dr_core)

if(FUZZ)
  file(GLOB FUZZ_SOURCES ${ROOT}/test/fuzz/fuzz_*.cpp)
  foreach(src ${FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} dr_core)
    target_precompile_headers(${name} REUSE_FROM dr_core)
  endforeach()
endif()
