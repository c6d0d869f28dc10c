#pragma once
// What the commands that apply a fitted model compute for one sequence (generate, forecast,
// impute), in the data's units: the CLI writes it to files, the Python module hands it to numpy.
// Inference itself is infer_posteriors / run_inference (solvers/train/fit.h, inference.h), the
// segmentation segment_states (segment.h).

#include <cstdint>
#include <vector>

#include "ceres_model/parameters.h"
#include "datasets/sequence.h"
#include "solvers/train/fit.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/infer/generate.h"
#include "solvers/model/model.h"

namespace switchdyn {

// The dynamics rolled forward from the first max(lags) frames' latents and the state
// distribution of the last of them (roll_dynamics).
struct GeneratedFrames {
  RowMatrix frames;                  // steps x D, the mean path, data units
  std::vector<int> states;           // of the mean path
  std::vector<RowMatrix> samples;    // per sampled path, steps x D
  std::vector<std::vector<int>> sample_states;
};
GeneratedFrames generate_from(const Model& model, const VariationalParams& posterior, const GenerateOptions& options);

// The context of a forecast: the sequence less its last `holdout` frames (0: all of it), after
// checking the value range of every frame (the held-out ones are scored); InputError when fewer
// than max(lags) + 1 frames would remain.
Sequence forecast_context(const Sequence& full, int holdout, int max_lag);

// The next `steps` frames after a context (its normalised frames and posterior): forecast_from
// from the last max(lags) latents, with the residual of the context's last frame carried
// (carry_forecast_residual); mean and sd in data units.
struct FrameForecast {
  RowMatrix mean, sd;  // steps x D
  std::vector<int> states;
};
FrameForecast forecast_after(const Model& model, const RowMatrix& normalised_context, const VariationalParams& posterior,
                             int steps, int samples, uint64_t seed);

// The missing entries of `values` filled by the imputer from the posterior's reconstruction, and
// their sd: the reconstruction's, and for a residual imputer the interpolated residual's drift
// beside it (models of format version 1 record none: the reconstruction's alone); 0 where observed.
struct Imputation {
  RowMatrix mean;          // the imputed data (the reconstruction mean alone: recon_mean)
  RowMatrix recon_mean;    // W m_t + b, data units
  RowMatrix sd;
};
Imputation impute_from(const Model& model, const RowMatrix& values, const VariationalParams& posterior, Imputer imputer);

// The combined imputer (Imputer::kCombined): the residual spline (the model's reconstruction,
// which reads every marker through the latent dynamics, plus this marker's own residual), the
// rigid-body fill over every marker weighted by rigidity and the PCA-regression fill from the
// other markers (marker_fills.h) and a cubic spline
// of the marker's own values, averaged with weights per gap length (0.5 s and 1 s bounds: under
// 15 and 30 frames without a frame rate) fitted on a further 10% of the observed entries hidden
// in gaps of 0.1-2 s, which the model's posterior is inferred again to fill (fill_combination.h).
// Its sd: the validation error of the average, spread over each gap as a Brownian bridge. On
// x/y/z markers the average is then pulled softly towards the marker's distances to its most
// rigid observed neighbours (constrain_marker_distances, after Tits et al. 2018), which narrows
// the sd. Fewer than 50 validation entries to fit the weights on (a short recording): the
// residual spline.
Imputation impute_combined(const Model& model, const Sequence& sequence, const VariationalParams& posterior,
                           const InferOptions& infer);

}  // namespace switchdyn
