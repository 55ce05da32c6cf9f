# control::PidController: trajectory tracking (PID on speed, pure pursuit on the path).
add_library(iahrl_control_core STATIC src/tracking_controller.cpp)
target_include_directories(iahrl_control_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_control_core PUBLIC iahrl_driving_core PRIVATE iahrl_warnings)
iahrl_add_component(iahrl_control_components SOURCES pid_controller_component.cpp
                    LIBS iahrl_control_core iahrl_driving_msgs)
