find_package(GTest REQUIRED)
include(IahrlTesting)

# Shared test helpers: loopback-only participants, per-test domain ids, field patterns.
find_package(yaml-cpp REQUIRED)
add_library(iahrl_test_support STATIC support/src/isolation.cpp support/src/pattern.cpp
                                      support/src/harness.cpp)
target_include_directories(iahrl_test_support PUBLIC support/include)
target_link_libraries(iahrl_test_support PUBLIC iahrl::graph GTest::gtest fastrtps
                                         PRIVATE yaml-cpp iahrl_warnings)

# Messages that exist only to prove the checks have teeth (not part of iahrl::interfaces).
iahrl_add_interfaces(iahrl_test_msgs DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/interop/msg/iahrl_test_msgs
                     NO_LAYOUT_CHECK)

# Shared memory left behind (tests/shm_leftovers.sh): every test made with the helpers of
# tools/cmake/IahrlTesting.cmake requires this fixture, so the check runs after the last of them.
add_test(NAME shm_baseline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shm_leftovers.sh baseline
                                   $<TARGET_FILE:iahrl> ${CMAKE_BINARY_DIR}/shm_baseline.txt)
add_test(NAME shm_leftovers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shm_leftovers.sh check
                                    $<TARGET_FILE:iahrl> ${CMAKE_BINARY_DIR}/shm_baseline.txt)
set_tests_properties(shm_baseline PROPERTIES FIXTURES_SETUP iahrl_shm)
set_tests_properties(shm_leftovers PROPERTIES FIXTURES_CLEANUP iahrl_shm)

add_subdirectory(interfaces)
add_subdirectory(interop)
add_subdirectory(graph)

# House style: every tracked source is clang-formatted (.clang-format at the root).
find_program(IAHRL_CLANG_FORMAT clang-format)
if(IAHRL_CLANG_FORMAT)
  add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/tools/check_format.sh)
endif()
# Components depend on graph/, idl/ and components/driving_core/ only.
add_test(NAME components_layering
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/components_layering_test.sh ${PROJECT_SOURCE_DIR})
# The component template's generator (tools/new_component.sh) on a scratch copy.
add_test(NAME new_component_generator
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/new_component_test.sh ${PROJECT_SOURCE_DIR})
add_subdirectory(recorder)
add_subdirectory(driving_core)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(eval)
add_subdirectory(route)
add_subdirectory(perception)
add_subdirectory(imagination)
add_subdirectory(decision)
add_subdirectory(_template)

# The in-process stack (tools/rollout) drives the graph's episodes; the oracle bounds always-go.
iahrl_add_isolated_test(rollout_matches_graph
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rollout/rollout_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
  TIMEOUT 300)

# tools/experiment.py's intervals and paired test against values worked out by hand.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME experiment_stats COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/experiment_stats_test.py)
# tools/compare_variants.py's paired comparison of two variants on hand-made run records.
add_test(NAME compare_variants COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/compare_variants_test.py)
# tools/experiment.py's record of a training graph's parameters, through `iahrl graph --params`.
add_test(NAME experiment_params COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/experiment_params_test.py
         ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# tools/render_episode.py on a recorded episode of the five-way graph: pictures not blank, the
# vehicle boxes counted by colour, the attended ones magenta, the GIF.
iahrl_add_isolated_test(render_episode
  COMMAND ${IAHRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/render_episode_test.py ${CMAKE_BINARY_DIR}
          ${PROJECT_SOURCE_DIR}
  TIMEOUT 400)
# tools/attention.py's comparison and tools/study.py's tables on hand-made inputs.
add_test(NAME studies COMMAND ${IAHRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/studies_test.py)
