cmake_minimum_required(VERSION 3.10)
project(drone_racing)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs rosgraph_msgs diagnostic_msgs
  tf2 tf2_ros tf2_eigen message_generation dynamic_reconfigure)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES
  RateThrust.msg IRMarker.msg IRMarkerArray.msg GateEstimate.msg GateEstimateArray.msg
  PolynomialTrajectory.msg FlatReference.msg RaceStatus.msg LockstepTick.msg)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)
generate_dynamic_reconfigure_options(cfg/Controller.cfg)

catkin_package(CATKIN_DEPENDS message_runtime roscpp std_msgs geometry_msgs sensor_msgs nav_msgs)

# ---- ROS-free core: one library per module under src/core (see DESIGN.md) ----
# Each module globs its own folder, so a module can be built and tested alone
# (`scripts/build.sh test_planning`).
function(dr_module name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/${name}/*.cpp)
  if(srcs)
    add_library(dr_${name} ${srcs})
    target_include_directories(dr_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
    target_link_libraries(dr_${name} PUBLIC ${ARGN})
  else()  # header-only (or not written yet)
    add_library(dr_${name} INTERFACE)
    target_include_directories(dr_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
    target_link_libraries(dr_${name} INTERFACE ${ARGN})
  endif()
endfunction()
dr_module(common Eigen3::Eigen yaml-cpp)
dr_module(dynamics dr_common)
dr_module(sim dr_dynamics ${OpenCV_LIBS})
dr_module(planning dr_common Ceres::ceres)
dr_module(control dr_common)
dr_module(perception dr_common ${OpenCV_LIBS})
dr_module(estimation dr_common)
dr_module(race dr_sim dr_planning dr_control dr_perception dr_estimation)
target_compile_definitions(dr_common PRIVATE DR_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
set(DR_CORE_LIBS dr_race dr_sim dr_dynamics dr_planning dr_control dr_perception dr_estimation dr_common)

# ---- ROS glue shared by the nodes (message conversions, parameter loading) ----
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/nodes/common/*.cpp)
add_library(drone_racing_ros ${ROS_SOURCES})
target_include_directories(drone_racing_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes ${catkin_INCLUDE_DIRS} ${CATKIN_DEVEL_PREFIX}/include)
target_link_libraries(drone_racing_ros PUBLIC ${DR_CORE_LIBS} ${catkin_LIBRARIES})
add_dependencies(drone_racing_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

# ---- one executable per node: src/nodes/<name>_node.cpp ----
file(GLOB NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*_node.cpp)
foreach(src ${NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} drone_racing_ros)
endforeach()

# ---- command-line tools: src/tools/<name>.cpp; bench_* link Google Benchmark ----
find_package(benchmark QUIET)
file(GLOB TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
foreach(src ${TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^bench_")
    if(benchmark_FOUND)
      add_executable(${name} ${src})
      target_link_libraries(${name} ${DR_CORE_LIBS} benchmark::benchmark)
    endif()
  else()
    add_executable(${name} ${src})
    target_link_libraries(${name} ${DR_CORE_LIBS})
  endif()
endforeach()

# ---- tests: gtest units (no master) and rostest integration ----
if(CATKIN_ENABLE_TESTING)
  # test/core/<module>/*.cpp -> test_<module> (gtest, no master)
  foreach(m common dynamics sim planning control perception estimation race)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/core/${m}/*.cpp)
    if(tsrcs)
      catkin_add_gtest(test_${m} ${tsrcs})
      target_link_libraries(test_${m} ${DR_CORE_LIBS} gtest_main)
      target_compile_definitions(test_${m} PRIVATE
        DR_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    endif()
  endforeach()

  # install_deps.sh, package.xml and what the code imports, links and runs agree (a bare machine works)
  catkin_run_tests_target(deps check_deps check_deps.xml COMMAND
    "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/deps/check_deps.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/check_deps.xml")

  # Python tests of the tools and of campaigns (test/tools, test/campaign): each writes its JUnit XML.
  foreach(t tools/test_batch_racer campaign/test_runner campaign/test_worker_loss campaign/test_tune
          campaign/test_errors campaign/test_report)
    get_filename_component(n ${t} NAME)
    catkin_run_tests_target(python ${n} ${n}.xml COMMAND
      "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/${t}.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${n}.xml"
      DEPENDENCIES batch_racer)
  endforeach()

  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS CONFIGURE_DEPENDS test/integration/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
