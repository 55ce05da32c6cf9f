add_test(NAME sim_networks COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/networks_test.sh ${CMAKE_BINARY_DIR})
iahrl_add_gtest(sim_core_test SOURCES sim_core_test.cpp LIBS iahrl_sim)
iahrl_add_gtest(sim_env_test SOURCES sim_env_test.cpp LIBS iahrl_sim TIMEOUT 300)
iahrl_add_gtest(sim_bridge_test SOURCES bridge_test.cpp LIBS iahrl_test_support TIMEOUT 120)
# The driving container killed mid-episode: the episode is aborted (never a success), the
# container respawned, the run finished; the episodes before the fault as without it.
iahrl_add_isolated_test(sim_abort_respawn
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/abort_test.sh ${CMAKE_BINARY_DIR} TIMEOUT 600)
# A Cyclone DDS peer floods every plain topic the driving stack reads with malformed samples:
# the stack's episodes are the same as without it.
iahrl_add_gtest(sim_malformed_peer_test SOURCES malformed_peer_test.cpp
                LIBS iahrl_cyclone_peer_lib iahrl::interfaces TIMEOUT 600)
target_compile_definitions(sim_malformed_peer_test PRIVATE IAHRL_BIN="$<TARGET_FILE:iahrl>"
                           IAHRL_SOURCE="${PROJECT_SOURCE_DIR}")
