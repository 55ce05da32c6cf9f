iahrl_add_gtest(graph_basics_test SOURCES basics_test.cpp LIBS yaml-cpp iahrl_files)
iahrl_add_gtest(graph_bringup_test SOURCES bringup_test.cpp LIBS yaml-cpp)
iahrl_add_gtest(graph_shm_files_test SOURCES shm_files_test.cpp)
target_compile_definitions(graph_bringup_test PRIVATE
  IAHRL_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bringup_corpus"
  IAHRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
iahrl_add_gtest(graph_container_test SOURCES container_test.cpp LIBS iahrl::interfaces TIMEOUT 180)
iahrl_add_gtest(graph_step_sync_test SOURCES step_sync_test.cpp LIBS iahrl::interfaces TIMEOUT 120)
iahrl_add_gtest(graph_param_services_test SOURCES param_services_test.cpp LIBS iahrl::interfaces
                TIMEOUT 120)
iahrl_add_gtest(graph_ros_presence_test SOURCES ros_presence_test.cpp
                LIBS iahrl_cyclone_peer_lib iahrl::interfaces TIMEOUT 120)

# The CLI and launcher against live graphs.
iahrl_add_isolated_test(graph_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:iahrl> ${PROJECT_SOURCE_DIR}
  TIMEOUT 180)
iahrl_add_isolated_test(graph_profile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/profile_test.sh $<TARGET_FILE:iahrl> ${PROJECT_SOURCE_DIR}
  TIMEOUT 60)
file(GLOB smoke_graphs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/bringup/*.yaml)
foreach(graph IN LISTS smoke_graphs)
  get_filename_component(name ${graph} NAME_WE)
  iahrl_add_isolated_test(bringup_${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh $<TARGET_FILE:iahrl> ${graph} TIMEOUT 120)
endforeach()
# DDS Security: keystores (checked with the openssl command) and secure containers.
iahrl_add_gtest(graph_security_test SOURCES security_test.cpp LIBS iahrl::interfaces TIMEOUT 180)
# ROS 2 Jazzy's discovery variables across two hosts (network namespaces made by the test).
iahrl_add_isolated_test(graph_discovery_netns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/discovery_netns_test.sh $<TARGET_FILE:iahrl>
          ${PROJECT_SOURCE_DIR}/bringup/talker_listener.yaml
  TIMEOUT 240)
set_tests_properties(graph_discovery_netns PROPERTIES SKIP_RETURN_CODE 77)
# The driving stack under Enforce in two enclaves, recorded and echoed by permitted and refused
# outsiders.
iahrl_add_isolated_test(graph_secure_stack
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/secure_stack_test.sh ${PROJECT_BINARY_DIR} TIMEOUT 400)
if(IAHRL_SANITIZE MATCHES address)
  set_property(TEST graph_secure_stack APPEND PROPERTY ENVIRONMENT_MODIFICATION
               "ASAN_OPTIONS=string_append::detect_leaks=0")
  # Fast DDS 2.9's security plugins leak on their refusal paths (a handshake with a certificate of
  # another CA, a participant whose permissions fail to validate), in stacks too deep for LSan to
  # attribute to them: the DDS tests run without leak detection, and the keystore tests (iahrl's
  # own use of OpenSSL) run again with it.
  set_property(TEST graph_security_test APPEND PROPERTY ENVIRONMENT_MODIFICATION
               "ASAN_OPTIONS=string_append::detect_leaks=0")
  iahrl_add_isolated_test(graph_security_keystore_leaks
                          COMMAND graph_security_test --gtest_filter=Keystore.*)
endif()
