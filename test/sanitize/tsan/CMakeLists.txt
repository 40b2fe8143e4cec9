# The nodelets of the race (the six nodes and their ROS glue, src/nodes) built with ThreadSanitizer into
# one plugin library, lib/libdrone_racing_nodes.so of this build's prefix: with that prefix first on
# CMAKE_PREFIX_PATH the nodelet manager loads it instead of the workspace's. The ROS-free core is linked from
# the workspace, uninstrumented (it holds no state two nodes share). Driven by scripts/sanitize.sh, which
# builds the workspace first (the generated message headers) and runs the manager with the TSan runtime
# preloaded (race.launch manager_prefix); not part of the catkin build.
cmake_minimum_required(VERSION 3.16)
project(drone_racing_tsan CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
get_filename_component(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../../.. ABSOLUTE)
set(DR_WS "${ROOT}/.ws" CACHE PATH "the catkin workspace of scripts/build.sh")

find_package(catkin REQUIRED COMPONENTS diagnostic_msgs dynamic_reconfigure geometry_msgs nav_msgs nodelet pluginlib
  roscpp rosgraph_msgs sensor_msgs std_msgs std_srvs tf2 tf2_eigen tf2_msgs tf2_ros visualization_msgs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
find_package(yaml-cpp REQUIRED)

# g++: its runtime is a shared library (libtsan.so), which the manager preloads (clang 14's shared TSan
# runtime crashes when preloaded, even into /bin/true, on this kernel).
add_compile_options(-fsanitize=thread -O1 -g1 -fno-omit-frame-pointer)
add_link_options(-fsanitize=thread)

file(GLOB GLUE ${ROOT}/src/nodes/common/*.cpp)
set(NODES controller gate_perception long_horizon_planner short_horizon_planner sim_bridge state_estimator)
list(TRANSFORM NODES PREPEND ${ROOT}/src/nodes/)
list(TRANSFORM NODES APPEND _node.cpp)
add_library(drone_racing_nodes SHARED ${GLUE} ${NODES})
target_include_directories(drone_racing_nodes PRIVATE ${ROOT}/src/nodes ${ROOT}/src/core ${ROOT}/include
  ${DR_WS}/devel/include ${catkin_INCLUDE_DIRS})
set(CORE race sim dynamics planning control perception estimation common)
list(TRANSFORM CORE PREPEND ${DR_WS}/devel/lib/libdr_)
list(TRANSFORM CORE APPEND .so)
target_link_libraries(drone_racing_nodes ${CORE} ${catkin_LIBRARIES} Eigen3::Eigen yaml-cpp ${OpenCV_LIBS})
set_target_properties(drone_racing_nodes PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/prefix/lib)
