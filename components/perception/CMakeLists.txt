# perception::Predictor: the m nearest relevant vehicles' predicted trajectories.
add_library(iahrl_perception_core STATIC src/predictor.cpp)
target_include_directories(iahrl_perception_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_perception_core PUBLIC iahrl_driving_core PRIVATE iahrl_warnings)
iahrl_add_component(iahrl_perception_components SOURCES predictor_component.cpp LIBS iahrl_perception_core iahrl_driving_msgs)
