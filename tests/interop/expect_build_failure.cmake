# ctest -P script: building TARGET in BUILD_DIR must fail with output matching EXPECT.
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET}
                OUTPUT_VARIABLE out ERROR_VARIABLE out RESULT_VARIABLE rc)
if(rc EQUAL 0)
  message(FATAL_ERROR "${TARGET} built, but it must fail to compile")
endif()
if(NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "${TARGET} failed, but its output does not match '${EXPECT}':\n${out}")
endif()
message(STATUS "${TARGET} failed to build as expected: '${EXPECT}'")
