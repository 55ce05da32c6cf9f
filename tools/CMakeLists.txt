find_package(yaml-cpp REQUIRED)
add_executable(iahrl iahrl/main.cpp iahrl/bag.cpp iahrl/launch.cpp iahrl/introspect.cpp)
target_link_libraries(iahrl PRIVATE iahrl::graph yaml-cpp iahrl_warnings)
set_target_properties(iahrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
add_subdirectory(bench)

# iahrl_export_policy: a training checkpoint's policy network as a small policy file.
add_executable(iahrl_export_policy policy/export_policy.cpp)
target_link_libraries(iahrl_export_policy PRIVATE iahrl_decision_core iahrl_warnings)
set_target_properties(iahrl_export_policy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
