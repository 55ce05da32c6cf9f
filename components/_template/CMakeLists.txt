# skeleton::EgoSpeedLimit: the core library (no DDS) and the component library.
add_library(iahrl_skeleton_core STATIC src/skeleton_core.cpp)
target_include_directories(iahrl_skeleton_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(iahrl_skeleton_core PRIVATE iahrl_warnings)
iahrl_add_component(iahrl_skeleton_components SOURCES skeleton_component.cpp
                    LIBS iahrl_skeleton_core)
