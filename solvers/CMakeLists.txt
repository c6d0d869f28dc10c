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
  train/latent_size.cc
  train/model_selection.cc
  train/prefit.cc
  train/restarts.cc
  train/banded_variational_solver.cc
  train/round_solver.cc
  train/transition_weight_solver.cc
  train/rounds.cc
  train/stop_rules.cc
  train/validated_rounds.cc
  variational/elbo.cc
  variational/elbo_problem.cc
  variational/hmm_chain.cc
  variational/state_posterior.cc
  infer/apply_model.cc
  infer/forecast_combination.cc
  infer/adaptive_forecast.cc
  infer/generate.cc
  infer/inference.cc
  infer/posterior_inference.cc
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
  runtime/distributed.cc
  runtime/parallel.cc)
# The MPI process group: its own library, linked by the CLI only, so that the library and its
# installed package need no MPI (see SWITCHDYN_MPI in the top-level CMakeLists.txt).
if(SWITCHDYN_HAVE_MPI)
  add_library(switchdyn_mpi STATIC runtime/distributed_mpi.cc)
  target_link_libraries(switchdyn_mpi PUBLIC switchdyn PRIVATE MPI::MPI_CXX)
  target_compile_options(switchdyn_mpi PRIVATE -Wall -Wextra)
endif()
