find_package(yaml-cpp REQUIRED)
add_executable(iahrl iahrl/main.cpp iahrl/bag.cpp iahrl/launch.cpp iahrl/introspect.cpp iahrl/param.cpp
                     iahrl/security.cpp iahrl/shm.cpp)
target_link_libraries(iahrl PRIVATE iahrl::graph yaml-cpp iahrl_warnings)
set_target_properties(iahrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
add_subdirectory(bench)

# iahrl_export_policy: a training checkpoint's policy network as a small policy file.
add_executable(iahrl_export_policy policy/export_policy.cpp)
target_link_libraries(iahrl_export_policy PRIVATE iahrl_decision_core iahrl_warnings)
set_target_properties(iahrl_export_policy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

# iahrl_rollout: scripted and privileged (oracle) high levels on the in-process driving stack.
add_library(iahrl_rollout_pipeline STATIC rollout/pipeline.cpp)
target_include_directories(iahrl_rollout_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/rollout)
target_link_libraries(iahrl_rollout_pipeline
  PUBLIC iahrl_sim iahrl_route_core iahrl_perception_core iahrl_imagination_core
         iahrl_control_core iahrl_driving_msgs
  PRIVATE iahrl_warnings)
add_executable(iahrl_rollout rollout/rollout_main.cpp)
target_link_libraries(iahrl_rollout PRIVATE iahrl_rollout_pipeline iahrl_eval_core iahrl_decision_core iahrl_warnings)
set_target_properties(iahrl_rollout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

# iahrl_clone_policy: the policy network fitted to the oracle's recorded choices.
add_executable(iahrl_clone_policy policy/clone_policy.cpp)
target_link_libraries(iahrl_clone_policy PRIVATE iahrl_decision_core iahrl_warnings)
set_target_properties(iahrl_clone_policy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
