# imagination::FrenetImagination: one Werling Frenet-optimal behaviour per high-level action.
add_library(iahrl_imagination_core STATIC src/frenet.cpp src/planner.cpp)
target_include_directories(iahrl_imagination_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_imagination_core PUBLIC iahrl_driving_core PRIVATE iahrl_warnings)
iahrl_add_component(iahrl_imagination_components SOURCES frenet_imagination_component.cpp
                    LIBS iahrl_imagination_core iahrl_driving_msgs)
