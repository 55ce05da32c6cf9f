iahrl_add_gtest(route_test SOURCES route_test.cpp LIBS iahrl_route_core iahrl_test_support TIMEOUT 300)
