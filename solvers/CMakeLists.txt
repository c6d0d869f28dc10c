target_sources(switchdyn PRIVATE
  elbo.cc
  elbo_problem.cc
  fit.cc
  gap_filling.cc
  generate.cc
  inference.cc
  initialize.cc
  metrics.cc
  model_io.cc
  checked_file.cc
  checkpoint.cc
  normalization.cc
  predict.cc
  restarts.cc
  segment.cc
  state_posterior.cc)
