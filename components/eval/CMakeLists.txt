# eval::Metrics: AR/AS/SR/CR over episodes, written as JSON, CSV and Markdown.
add_library(iahrl_eval_core STATIC src/metrics_core.cpp)
target_include_directories(iahrl_eval_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_eval_core PUBLIC iahrl_driving_core PRIVATE iahrl_files iahrl_warnings)
iahrl_add_component(iahrl_eval_components SOURCES metrics_component.cpp LIBS iahrl_eval_core iahrl_driving_msgs)
