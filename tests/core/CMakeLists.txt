switchdyn_test(core_tests csv_test.cc cost_gradient_test.cc)
