add_test(NAME sim_networks COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/networks_test.sh ${CMAKE_BINARY_DIR})
