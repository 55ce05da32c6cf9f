# Benchmarks: each prints ratios measured in one run (never timing assertions in ctest).
iahrl_add_interfaces(iahrl_bench_msgs DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/msg/iahrl_bench_msgs)

iahrl_add_component(iahrl_bench_components SOURCES hop_latency/bench_components.cpp
                    LIBS iahrl_iahrl_bench_msgs)
add_executable(iahrl_bench_hop_latency hop_latency/hop_latency.cpp)
target_link_libraries(iahrl_bench_hop_latency PRIVATE iahrl::graph iahrl_warnings)
set_target_properties(iahrl_bench_hop_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_record record/record_bench.cpp)
target_link_libraries(iahrl_bench_record PRIVATE iahrl::graph iahrl_warnings)
set_target_properties(iahrl_bench_record PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_sim_steps sim_steps/sim_steps.cpp)
target_link_libraries(iahrl_bench_sim_steps PRIVATE iahrl_sim iahrl_control_core iahrl_warnings)
set_target_properties(iahrl_bench_sim_steps PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_frenet frenet/frenet_bench.cpp)
target_link_libraries(iahrl_bench_frenet PRIVATE iahrl_imagination_core iahrl_warnings)
set_target_properties(iahrl_bench_frenet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_train train/train_bench.cpp)
target_link_libraries(iahrl_bench_train PRIVATE iahrl_decision_core iahrl_warnings)
target_compile_definitions(iahrl_bench_train PRIVATE IAHRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(iahrl_bench_train PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_udp_guard udp_guard/udp_guard_bench.cpp)
target_link_libraries(iahrl_bench_udp_guard PRIVATE iahrl::graph iahrl_warnings)
set_target_properties(iahrl_bench_udp_guard PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_publish publish/publish_bench.cpp)
target_link_libraries(iahrl_bench_publish PRIVATE iahrl::graph iahrl_warnings)
set_target_properties(iahrl_bench_publish PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})

add_executable(iahrl_bench_checks checks/checks_bench.cpp)
target_link_libraries(iahrl_bench_checks PRIVATE iahrl_driving_msgs iahrl_warnings)
set_target_properties(iahrl_bench_checks PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
