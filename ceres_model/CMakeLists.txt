target_sources(switchdyn PRIVATE model_config.cc transition.cc parameters.cc reconstruction_cost.cc frame_reconstruction_cost.cc transition_derivatives.cc transition_kl_cost.cc)
