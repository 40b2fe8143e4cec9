cmake_minimum_required(VERSION 3.10)
project(drone_racing_example_controller)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# drone_racing exports its plugin interface (include/drone_racing/plugins.h) and the core headers it uses.
find_package(catkin REQUIRED COMPONENTS drone_racing pluginlib roscpp)
find_package(Eigen3 REQUIRED NO_MODULE)
catkin_package(CATKIN_DEPENDS drone_racing pluginlib roscpp)

add_library(${PROJECT_NAME} MODULE src/pd_controller.cpp)
target_include_directories(${PROJECT_NAME} PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(${PROJECT_NAME} ${catkin_LIBRARIES} Eigen3::Eigen)
add_dependencies(${PROJECT_NAME} ${catkin_EXPORTED_TARGETS})

install(TARGETS ${PROJECT_NAME} LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
