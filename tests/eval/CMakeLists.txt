iahrl_add_gtest(metrics_test SOURCES metrics_test.cpp LIBS iahrl_eval_core)
