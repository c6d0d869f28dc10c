switchdyn_test(core_tests csv_test.cc cost_gradient_test.cc kl_terms_test.cc state_posterior_test.cc model_test.cc
               analysis_test.cc generative_problems_test.cc forecast_combination_test.cc)
switchdyn_test(numeric_range_test numeric_range_test.cc)
switchdyn_test(pendulum_regression_test pendulum_regression_test.cc)
switchdyn_test(selection_tests selection_test.cc)
switchdyn_test(walking_prediction_test walking_prediction_test.cc)
switchdyn_test(validated_rounds_test validated_rounds_test.cc)
switchdyn_test(long_recording_test long_recording_test.cc)
