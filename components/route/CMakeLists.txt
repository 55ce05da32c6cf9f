# route::OmplRoutePlanner: the ego's reference path with OMPL (Reeds-Shepp, RRTConnect/RRT*).
# Debian's omplConfig.cmake lists libboost_*.so development links that libompl-dev does not
# pull in, so the library and headers are found directly (libompl.so brings its Boost runtime).
find_library(IAHRL_OMPL_LIBRARY NAMES ompl REQUIRED)
find_path(IAHRL_OMPL_INCLUDE_DIR ompl/config.h PATH_SUFFIXES ompl-1.5 REQUIRED)
find_package(Eigen3 REQUIRED)
add_library(iahrl_route_core STATIC src/route_planner.cpp)
target_include_directories(iahrl_route_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(iahrl_route_core SYSTEM PRIVATE ${IAHRL_OMPL_INCLUDE_DIR})
target_link_libraries(iahrl_route_core PUBLIC iahrl_driving_core PRIVATE ${IAHRL_OMPL_LIBRARY} Eigen3::Eigen
                      iahrl_warnings)
iahrl_add_component(iahrl_route_components SOURCES route_planner_component.cpp LIBS iahrl_route_core iahrl_driving_msgs)
