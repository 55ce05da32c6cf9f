iahrl_add_gtest(sac_test SOURCES sac_test.cpp LIBS iahrl_decision_core TIMEOUT 300)
iahrl_add_gtest(decision_golden_test SOURCES golden_test.cpp LIBS iahrl_decision_core)
target_compile_definitions(decision_golden_test PRIVATE
  IAHRL_GOLDEN_FILE="${CMAKE_CURRENT_SOURCE_DIR}/golden/networks.txt")
iahrl_add_isolated_test(decision_resume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:iahrl>
                        ${PROJECT_SOURCE_DIR} TIMEOUT 400)
iahrl_add_isolated_test(decision_shipped_policies COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shipped_policies_test.sh
                        $<TARGET_FILE:iahrl> ${PROJECT_SOURCE_DIR} TIMEOUT 600)
iahrl_add_gtest(decision_observation_test SOURCES observation_test.cpp LIBS iahrl_decision_core)
# The actor and learner roles of decision::AttentionSac in the harness (transitions, lost ones,
# parameters and their rejection).
iahrl_add_gtest(decision_roles_test SOURCES roles_test.cpp LIBS iahrl_test_support TIMEOUT 120)
# Distributed training: an actor and then the learner killed and restarted (one host), and the
# learner and two actors in two network namespaces joined by a veth pair (skipped without them).
iahrl_add_isolated_test(decision_distributed
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed_test.sh $<TARGET_FILE:iahrl> ${PROJECT_SOURCE_DIR}
  TIMEOUT 400)
set_tests_properties(decision_distributed PROPERTIES SKIP_RETURN_CODE 77)
# decision::RandomPolicy in the harness: a start offered again draws as a fresh start does.
iahrl_add_gtest(decision_random_policy_test SOURCES random_policy_test.cpp LIBS iahrl_test_support TIMEOUT 120)
