cmake_minimum_required(VERSION 3.10)
project(drone_racing)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  diagnostic_msgs dynamic_reconfigure geometry_msgs message_generation nav_msgs nodelet pluginlib rosbag_storage roscpp
  rosgraph_msgs sensor_msgs std_msgs std_srvs tf2 tf2_eigen tf2_msgs tf2_ros topic_tools visualization_msgs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
set(Python3_EXECUTABLE ${PYTHON_EXECUTABLE})  # catkin's (/usr/bin/python3 in scripts/build.sh)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED)  # python/bindings: drone_racing.core
catkin_python_setup()  # python/drone_racing beside the generated drone_racing.msg (setup.py)

add_message_files(FILES
  FlatReference.msg GateEstimate.msg GateEstimateArray.msg IRMarker.msg IRMarkerArray.msg LockstepTick.msg
  PolynomialTrajectory.msg RaceStatus.msg RateThrust.msg)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)
generate_dynamic_reconfigure_options(cfg/Controller.cfg)

# Run-time dependencies of what this package installs (its messages, nodes, launch files). INCLUDE_DIRS and
# LIBRARIES: the plugin interface (include/drone_racing/plugins.h) and the core headers it uses, for
# another package's controller or planner (examples/example_controller).
catkin_package(INCLUDE_DIRS include src/core LIBRARIES dr_common dr_control dr_planning
  CATKIN_DEPENDS diagnostic_msgs dynamic_reconfigure geometry_msgs message_runtime nav_msgs nodelet pluginlib
  rosbag_storage roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2_msgs topic_tools visualization_msgs)

# ---- ROS-free core: one library per module under src/core (see DESIGN.md) ----
# Each module globs its own folder, so a module can be built and tested alone
# (`bash scripts/build.sh test_planning`). DR_DEPS_<module>: what it links.
set(DR_DEPS_common Eigen3::Eigen yaml-cpp)
set(DR_DEPS_dynamics dr_common)
set(DR_DEPS_sim dr_dynamics ${OpenCV_LIBS})
set(DR_DEPS_planning dr_common Ceres::ceres)
set(DR_DEPS_control dr_common)
set(DR_DEPS_perception dr_common ${OpenCV_LIBS})
set(DR_DEPS_estimation dr_common)
set(DR_DEPS_race dr_sim dr_planning dr_control dr_perception dr_estimation)
foreach(name common dynamics sim planning control perception estimation race)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/${name}/*.cpp)
  add_library(dr_${name} ${srcs})
  target_include_directories(dr_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/core)
  target_link_libraries(dr_${name} PUBLIC ${DR_DEPS_${name}})
endforeach()
target_compile_definitions(dr_common PRIVATE DR_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
set(DR_CORE_LIBS dr_race dr_sim dr_dynamics dr_planning dr_control dr_perception dr_estimation dr_common)

# ---- ROS glue shared by the nodes (message conversions, parameter loading) ----
file(GLOB ROS_SOURCES CONFIGURE_DEPENDS src/nodes/common/*.cpp)
add_library(${PROJECT_NAME}_ros ${ROS_SOURCES})
include_directories(${catkin_INCLUDE_DIRS})
target_include_directories(${PROJECT_NAME}_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(${PROJECT_NAME}_ros PUBLIC ${DR_CORE_LIBS} ${catkin_LIBRARIES})
add_dependencies(${PROJECT_NAME}_ros ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)

# ---- the nodes: one class each in src/nodes/<name>_node.cpp, all in one shared library that is also the
# nodelet plugin library (nodelet_plugins.xml); each node's executable is src/nodes/main.cpp calling the
# node's <name>Main in that library (the same class as a process or as a nodelet) ----
file(GLOB NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*_node.cpp)
set(NODELET_NODES controller gate_perception long_horizon_planner short_horizon_planner sim_bridge state_estimator)
set(NODELET_SOURCES)
foreach(n ${NODELET_NODES})
  list(APPEND NODELET_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/nodes/${n}_node.cpp)
endforeach()
add_library(${PROJECT_NAME}_nodes SHARED ${NODELET_SOURCES})
target_link_libraries(${PROJECT_NAME}_nodes ${PROJECT_NAME}_ros)
foreach(src ${NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_node$" "" base ${name})
  if(base IN_LIST NODELET_NODES)
    add_executable(${name} src/nodes/main.cpp)
    target_compile_definitions(${name} PRIVATE DR_NODE_MAIN=${base}Main)
    target_link_libraries(${name} ${PROJECT_NAME}_nodes)
  else()
    add_executable(${name} ${src})
    target_link_libraries(${name} ${PROJECT_NAME}_ros)
  endif()
endforeach()

# ---- the built-in controllers and planners as pluginlib plugins (plugins.xml, src/plugins/export.cpp) ----
add_library(${PROJECT_NAME}_plugins MODULE src/plugins/export.cpp)
target_link_libraries(${PROJECT_NAME}_plugins ${PROJECT_NAME}_ros)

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

# ---- the Python package (python/, docs/python.md): drone_racing.core, the core through pybind11, built into the
# devel space's drone_racing package beside the messages and installed with it ----
add_library(${PROJECT_NAME}_core MODULE python/bindings/core.cpp python/bindings/racing.cpp)
target_link_libraries(${PROJECT_NAME}_core PRIVATE pybind11::module ${DR_CORE_LIBS})
pybind11_extension(${PROJECT_NAME}_core)  # the extension's file name (core.cpython-311-...so)
set_target_properties(${PROJECT_NAME}_core PROPERTIES OUTPUT_NAME core CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS ${PROJECT_NAME}_core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})

# ---- the loopback bind shim (src/net/loopback_bind.c), preloaded by scripts/race_launch.py ----
add_library(dr_loopback MODULE src/net/loopback_bind.c)
target_link_libraries(dr_loopback ${CMAKE_DL_LIBS})
set_target_properties(dr_loopback PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_LIB_DESTINATION})

# ---- install space: `catkin_make install` gives a working package (test/integration/install_space.test) ----
set(DR_EXECUTABLES ${NODE_SOURCES} ${TOOL_SOURCES})
set(DR_INSTALL_TARGETS)
foreach(src ${DR_EXECUTABLES})
  get_filename_component(name ${src} NAME_WE)
  if(TARGET ${name})
    list(APPEND DR_INSTALL_TARGETS ${name})
  endif()
endforeach()
install(TARGETS ${DR_INSTALL_TARGETS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(TARGETS dr_common dr_control dr_dynamics dr_estimation dr_loopback dr_perception dr_planning dr_race dr_sim
  ${PROJECT_NAME}_nodes ${PROJECT_NAME}_plugins ${PROJECT_NAME}_ros
  ARCHIVE DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION} LIBRARY DESTINATION ${CATKIN_GLOBAL_LIB_DESTINATION})
catkin_install_python(PROGRAMS
  scripts/campaign.py scripts/plot_flight.py scripts/plot_gate_convergence.py scripts/plot_estimate.py
  scripts/race_launch.py scripts/race_report.py scripts/trail_markers.py scripts/tune.py scripts/generate_tracks.py
  scripts/compare_races.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/alphapilot_data.py scripts/course_file.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(PROGRAMS scripts/race.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/env.sh DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY config launch DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES nodelet_plugins.xml plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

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
  foreach(t tools/test_batch_racer tools/test_msg_md5 tools/test_course_file tools/test_tracks tools/test_point_mass_bound campaign/test_runner campaign/test_worker_loss campaign/test_tune
          campaign/test_errors campaign/test_report)
    get_filename_component(n ${t} NAME)
    catkin_run_tests_target(python ${n} ${n}.xml COMMAND
      "/usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test/${t}.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${n}.xml"
      DEPENDENCIES batch_racer print_gates point_mass_bound)
  endforeach()

  # The Python package's tests (test/python, docs/python.md): the core with Debian's python3, the Gymnasium
  # environment with .venv's (scripts/python_env.sh, made by scripts/install_deps.sh).
  foreach(t test_core:/usr/bin/python3 test_envs:${CMAKE_CURRENT_SOURCE_DIR}/.venv/bin/python3)
    string(REPLACE ":" ";" t ${t})
    list(GET t 0 n)
    list(GET t 1 py)
    catkin_run_tests_target(python ${n} ${n}.xml COMMAND
      "${py} ${CMAKE_CURRENT_SOURCE_DIR}/test/python/${n}.py --junit ${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/${n}.xml"
      DEPENDENCIES batch_racer ${PROJECT_NAME}_core)
  endforeach()

  find_package(rostest REQUIRED)
  file(GLOB ROSTESTS CONFIGURE_DEPENDS test/integration/*.test)
  foreach(t ${ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()
