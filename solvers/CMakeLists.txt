# The model (its type and file format), training, the variational E-step shared by training and
# inference, inference on new data, evaluation against baselines, and the thread/allocator runtime.
target_sources(switchdyn PRIVATE
  model/checked_file.cc
  model/model_io.cc
  model/normalization.cc
  model/value_range.cc
  train/ar_hmm.cc
  train/checkpoint.cc
  train/data_splits.cc
  train/fit.cc
  train/initialize.cc
  train/model_selection.cc
  train/restarts.cc
  train/validated_rounds.cc
  variational/elbo.cc
  variational/elbo_problem.cc
  variational/hmm_chain.cc
  variational/state_posterior.cc
  infer/apply_model.cc
  infer/forecast_combination.cc
  infer/generate.cc
  infer/inference.cc
  infer/predict.cc
  infer/segment.cc
  evaluate/baseline_segmenters.cc
  evaluate/fill_combination.cc
  evaluate/frame_features.cc
  evaluate/gap_filling.cc
  evaluate/marker_fills.cc
  evaluate/kmeans.cc
  evaluate/label_scoring.cc
  evaluate/metrics.cc
  evaluate/state_matching.cc
  runtime/allocator.cc
  runtime/parallel.cc)
