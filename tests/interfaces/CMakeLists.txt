iahrl_add_gtest(interfaces_test SOURCES type_table_test.cpp
                LIBS iahrl::interfaces iahrl_iahrl_test_msgs iahrl_rmw_dds_common_humble)
add_test(NAME interfaces_ros_package
         COMMAND ${IAHRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/ros_package_test.py ${PROJECT_SOURCE_DIR})
# RIHS01 hashes of msg_meta.py on empty messages, byte, bool and every container kind.
add_test(NAME interfaces_type_hash
         COMMAND ${IAHRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/type_hash_test.py ${PROJECT_SOURCE_DIR})
