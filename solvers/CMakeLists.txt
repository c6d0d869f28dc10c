target_sources(switchdyn PRIVATE
  elbo.cc
  elbo_problem.cc
  fit.cc
  inference.cc
  initialize.cc
  metrics.cc
  model_io.cc
  normalization.cc
  predict.cc
  state_posterior.cc)
