add_executable(iahrl iahrl/main.cpp iahrl/launch.cpp iahrl/introspect.cpp)
target_link_libraries(iahrl PRIVATE iahrl::graph iahrl_warnings)
set_target_properties(iahrl PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${IAHRL_BIN_DIR})
add_subdirectory(bench)
