# The driving core: geometry, lanes and the vehicle model that sim, route, perception,
# imagination and control share (libiahrl_driving_core, no DDS), and the road map's message
# conversion (iahrl_driving_msgs). No component includes another component's files; what they
# share lives here.
add_library(iahrl_driving_core SHARED src/core.cpp)
target_include_directories(iahrl_driving_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(iahrl_driving_core PRIVATE iahrl_warnings)
set_target_properties(iahrl_driving_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IAHRL_LIB_DIR})

add_library(iahrl_driving_msgs STATIC src/lane_map.cpp src/checks.cpp)
target_link_libraries(iahrl_driving_msgs PUBLIC iahrl_driving_core iahrl::interfaces
                                          PRIVATE iahrl_warnings)
set_target_properties(iahrl_driving_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
