iahrl_add_gtest(recorder_test SOURCES mcap_test.cpp recorder_test.cpp
                LIBS iahrl::interfaces iahrl_cyclone_peer_lib TIMEOUT 120)
target_sources(recorder_test PRIVATE ${PROJECT_SOURCE_DIR}/components/recorder/recorder_core.cpp)
target_include_directories(recorder_test PRIVATE ${PROJECT_SOURCE_DIR}/components/recorder)

# Independent readers from npm (installed by tools/quickstart.sh test; no registry at test
# time), kill -9, full disk, bad files.
iahrl_add_isolated_test(recorder_bags
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bag_test.sh $<TARGET_FILE:iahrl> ${PROJECT_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/npm/bag_readers
  TIMEOUT 400)
