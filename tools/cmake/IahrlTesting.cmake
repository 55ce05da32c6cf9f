# Test helpers. Every test gets its own DDS domain id (environment IAHRL_TEST_DOMAIN, read by
# tests/support's test_domain()), so tests run in parallel never see each other; tests/support
# also restricts every participant to loopback.
#
#   iahrl_add_gtest(<name> SOURCES <src>... [LIBS <lib>...] [TIMEOUT <s>] [LABELS <l>...])
#   iahrl_add_isolated_test(<name> COMMAND <cmd>... [TIMEOUT <s>] [WILL_FAIL] [LABELS <l>...])

set_property(GLOBAL PROPERTY IAHRL_NEXT_TEST_DOMAIN 10)

function(iahrl_next_test_domain out)
  get_property(d GLOBAL PROPERTY IAHRL_NEXT_TEST_DOMAIN)
  if(d GREATER 99)  # README, "DDS domains": the suite's are 10-99
    message(FATAL_ERROR "iahrl: out of DDS domain ids for tests (10-99)")
  endif()
  math(EXPR next "${d} + 1")
  set_property(GLOBAL PROPERTY IAHRL_NEXT_TEST_DOMAIN ${next})
  set(${out} ${d} PARENT_SCOPE)
endfunction()

function(iahrl_add_isolated_test name)
  cmake_parse_arguments(ARG "WILL_FAIL" "TIMEOUT" "COMMAND;LABELS;ENVIRONMENT" ${ARGN})
  if(NOT ARG_COMMAND)
    message(FATAL_ERROR "iahrl_add_isolated_test(${name}): COMMAND is required")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  iahrl_next_test_domain(domain)
  add_test(NAME ${name} COMMAND ${ARG_COMMAND})
  set_tests_properties(${name} PROPERTIES
    TIMEOUT ${ARG_TIMEOUT}
    ENVIRONMENT "IAHRL_TEST_DOMAIN=${domain};ROS_DOMAIN_ID=${domain};ROS_LOCALHOST_ONLY=1;${ARG_ENVIRONMENT}"
    LABELS "${ARG_LABELS}"
    FIXTURES_REQUIRED iahrl_shm)  # tests/CMakeLists.txt: the shared-memory check after the suite
  if(ARG_WILL_FAIL)
    set_tests_properties(${name} PROPERTIES WILL_FAIL TRUE)
  endif()
endfunction()

function(iahrl_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "iahrl_add_gtest(${name}): SOURCES is required")
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main GTest::gmock iahrl_test_support
                                        iahrl_warnings ${ARG_LIBS})
  set(timeout_args)
  if(ARG_TIMEOUT)
    set(timeout_args TIMEOUT ${ARG_TIMEOUT})
  endif()
  iahrl_add_isolated_test(${name} COMMAND ${name} ${timeout_args} LABELS ${ARG_LABELS})
endfunction()
