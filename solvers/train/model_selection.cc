#include "solvers/train/model_selection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "ceres_model/transition.h"
#include "datasets/errors.h"
#include "solvers/variational/elbo.h"
#include "solvers/infer/inference.h"
#include "solvers/runtime/parallel.h"
#include "solvers/infer/predict.h"
#include "solvers/train/restarts.h"

namespace switchdyn {

std::string to_string(Criterion criterion) {
  switch (criterion) {
    case Criterion::kHeldoutPredictive: return "predictive";
    case Criterion::kHeldoutElbo: return "elbo";
    case Criterion::kHeldoutNrmse: return "nrmse";
    case Criterion::kBic: return "bic";
  }
  return "?";
}

std::string describe(Criterion criterion) {
  switch (criterion) {
    case Criterion::kHeldoutPredictive: return "held-out one-step predictive log-likelihood per frame";
    case Criterion::kHeldoutElbo: return "held-out ELBO per frame";
    case Criterion::kHeldoutNrmse: return "held-out one-step NRMSE%";
    case Criterion::kBic: return "training BIC per frame";
  }
  return "?";
}

Criterion parse_criterion(const std::string& text) {
  if (text == "predictive") return Criterion::kHeldoutPredictive;
  if (text == "elbo") return Criterion::kHeldoutElbo;
  if (text == "nrmse") return Criterion::kHeldoutNrmse;
  if (text == "bic") return Criterion::kBic;
  throw InputError("--criterion: expected predictive, elbo, nrmse or bic, got '" + text + "'");
}

bool higher_is_better(Criterion criterion) {
  return criterion == Criterion::kHeldoutElbo || criterion == Criterion::kHeldoutPredictive;
}

long count_free_parameters(const ModelConfig& config, int channels, bool learn_initial_priors) {
  const long s = config.num_states, k = config.latent_dim;
  long p = channels * k + channels + 1;  // W, b, obs_sd
  p += s * TransitionLayout(config).size();
  if (s > 1) {
    p += s * (s - 1);                                                        // switching biases
    if (config.switching == SwitchType::kRecurrent) p += s * (s - 1) * k;  // switching weights
    p += s - 1;                                                              // first state
  }
  if (learn_initial_priors) p += config.max_lag() * 2 * k;
  return p;
}

namespace {

// Mean of the finite values and its standard error (0 with one value; NaN with none).
struct MeanAndSe {
  double mean = std::nan(""), se = std::nan("");
  int count = 0;
};
MeanAndSe mean_and_se(const std::vector<double>& values) {
  double sum = 0.0, sum_sq = 0.0;
  MeanAndSe m;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v;
    sum_sq += v * v;
    ++m.count;
  }
  if (m.count == 0) return m;
  const int n = m.count;
  m.mean = sum / n;
  m.se = n > 1 ? std::sqrt(std::max(0.0, (sum_sq - sum * sum / n) / (n - 1)) / n) : 0.0;
  return m;
}

}  // namespace

OneSeChoice one_standard_error_rule(const std::vector<double>& mean, const std::vector<double>& se,
                                    const std::vector<long>& complexity, bool higher_is_better) {
  OneSeChoice c;
  const double sign = higher_is_better ? 1.0 : -1.0;
  for (size_t i = 0; i < mean.size(); ++i) {
    if (std::isnan(mean[i])) continue;
    if (c.best < 0 || sign * mean[i] > sign * mean[c.best]) c.best = static_cast<int>(i);
  }
  if (c.best < 0) return c;
  const double margin = std::isfinite(se[c.best]) ? se[c.best] : 0.0;
  c.threshold = mean[c.best] - sign * margin;
  for (size_t i = 0; i < mean.size(); ++i) {
    if (std::isnan(mean[i]) || sign * mean[i] < sign * c.threshold) continue;
    if (c.chosen < 0 || complexity[i] < complexity[c.chosen]) c.chosen = static_cast<int>(i);
  }
  return c;
}

PairedChoice paired_one_standard_error_rule(const std::vector<std::vector<double>>& scores,
                                            const std::vector<long>& complexity, bool higher_is_better) {
  PairedChoice c;
  const double sign = higher_is_better ? 1.0 : -1.0;
  std::vector<double> mean(scores.size(), std::nan(""));
  for (size_t g = 0; g < scores.size(); ++g) {
    const MeanAndSe m = mean_and_se(scores[g]);
    mean[g] = m.mean;
    if (m.count && (c.best < 0 || sign * mean[g] > sign * mean[c.best])) c.best = static_cast<int>(g);
  }
  c.within.assign(scores.size(), false);
  if (c.best < 0) return c;
  for (size_t g = 0; g < scores.size(); ++g) {
    // Differences to the best on the replicates both have: their mean and its SE.
    std::vector<double> differences;  // <= 0 on average: the best is best
    for (size_t r = 0; r < scores[g].size() && r < scores[c.best].size(); ++r) {
      if (!std::isfinite(scores[g][r]) || !std::isfinite(scores[c.best][r])) continue;
      differences.push_back(sign * (scores[g][r] - scores[c.best][r]));
    }
    const MeanAndSe d = mean_and_se(differences);
    if (d.count == 0) continue;
    c.within[g] = d.mean >= -d.se;
    if (c.within[g] && (c.chosen < 0 || complexity[g] < complexity[c.chosen])) c.chosen = static_cast<int>(g);
  }
  return c;
}

namespace {

double observed_log_scale(const Model& model, const std::vector<Sequence>& sequences) {
  double sum = 0.0;
  for (const Sequence& s : sequences) sum += model.normalization.observed_log_scale(s.values);
  return sum;
}

}  // namespace

HeldoutScores score_heldout(const Model& model, const std::vector<Sequence>& test, const InferOptions& options) {
  // The smoothed protocol's posterior (ELBO, NRMSE), each frame's density from the filtered one.
  // NRMSE of the fitted dynamics' own forecast (corrected): the default combination's members
  // learnt online or taken from the data would blur the differences between the candidates.
  InferenceRun run = run_inference(model, test, PredictionProtocol::kSmoothed, options, Predictor::kCorrected);
  const std::vector<RowMatrix> normalised = normalise_for_model(model, test);
  for (size_t n = 0; n < test.size(); ++n) {
    run.sequences[n].log_density = filtered_log_densities(model, test[n].values, normalised[n], FilteredOptions());
  }
  HeldoutScores out;
  out.predictive_per_frame = predictive_log_density_per_frame(run);
  out.elbo_per_frame = elbo_per_frame(run);
  out.nrmse_percent = run.prediction_error.nrmse_percent();
  return out;
}

std::vector<ModelConfig> selection_grid(const ModelConfig& base, const std::vector<int>& states,
                                        const std::vector<int>& latent, const std::vector<std::vector<int>>& lags) {
  std::vector<ModelConfig> grid;
  for (const std::vector<int>& l : lags) {
    for (int k : latent) {
      for (int s : states) {
        ModelConfig c = base;
        c.num_states = s;
        c.latent_dim = k;
        c.lags = l;
        c.validate();
        grid.push_back(c);
      }
    }
  }
  return grid;
}

std::string describe_setting(const ModelConfig& config) {
  return "S=" + std::to_string(config.num_states) + " K=" + std::to_string(config.latent_dim) + " lags {" +
         format_lags(config.lags) + "}";
}

namespace {

ReplicateScore fit_and_score(const DataSplit& split, const ModelConfig& config, const SelectionOptions& options,
                             uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  FitOptions fit_options = options.fit;
  fit_options.seed = seed;
  fit_options.on_round = nullptr;
  const FitResult fit = options.restarts.restarts > 1 ? fit_with_restarts(split.train, config, fit_options, options.restarts)
                                                      : fit_model(split.train, config, fit_options);
  ReplicateScore r;
  r.seed = seed;
  InferOptions infer = options.infer;
  infer.seed = seed;
  infer.on_round = nullptr;
  const HeldoutScores held = score_heldout(fit.model, split.test, infer);
  r.score[static_cast<int>(Criterion::kHeldoutPredictive)] = held.predictive_per_frame;
  r.score[static_cast<int>(Criterion::kHeldoutElbo)] = held.elbo_per_frame;
  r.score[static_cast<int>(Criterion::kHeldoutNrmse)] = held.nrmse_percent;
  r.train_elbo = fit.report.final_terms.elbo() - observed_log_scale(fit.model, split.train);
  const double frames = static_cast<double>(fit.model.training_frames);
  const long p = count_free_parameters(config, static_cast<int>(fit.model.columns.size()), options.fit.learn_initial_priors);
  r.score[static_cast<int>(Criterion::kBic)] = (-2.0 * r.train_elbo + p * std::log(frames)) / frames;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace

std::string SelectionResult::explanation(Criterion criterion) const {
  const int i = static_cast<int>(criterion);
  const PairedChoice& c = choice[i];
  if (c.chosen < 0) return "no setting could be scored by the " + describe(criterion);
  const SettingSummary& best = settings[c.best];
  const SettingSummary& chosen = settings[c.chosen];
  char text[512];
  if (c.best == c.chosen) {
    std::snprintf(text, sizeof text,
                  "%s (%ld parameters) has the best mean %s (%.4g over %d fits), and every smaller model is worse "
                  "by more than one SE of its paired difference",
                  describe_setting(chosen.config).c_str(), chosen.parameters, describe(criterion).c_str(), best.mean[i],
                  best.replicates);
  } else {
    std::snprintf(text, sizeof text,
                  "%s (%ld parameters) is the smallest model within one paired SE of the best mean %s, that of %s "
                  "(%.4g against %.4g over %d fits)",
                  describe_setting(chosen.config).c_str(), chosen.parameters, describe(criterion).c_str(),
                  describe_setting(best.config).c_str(), chosen.mean[i], best.mean[i], best.replicates);
  }
  std::string out = text;
  const OneSeChoice& u = unpaired_choice[i];
  if (u.chosen >= 0 && u.chosen != c.chosen) {
    out += "; the unpaired rule (the best's SE over fits, " + std::to_string(best.se[i]).substr(0, 6) + ") would pick " +
           describe_setting(settings[u.chosen].config);
  }
  return out;
}

SelectionResult run_selection(const std::vector<DataSplit>& splits, const std::vector<ModelConfig>& grid,
                              const SelectionOptions& options) {
  if (splits.empty() || grid.empty()) throw InputError("model selection: nothing to fit (no splits or no settings)");
  SelectionResult result;
  for (const DataSplit& s : splits) result.split_names.push_back(s.name);
  const int channels = splits.front().train.front().num_channels();
  for (const ModelConfig& c : grid) {
    SettingSummary summary;
    summary.config = c;
    summary.parameters = count_free_parameters(c, channels, options.fit.learn_initial_priors);
    result.settings.push_back(summary);
  }
  // Every (setting, split, seed) is one independent job, listed in that order; the biggest
  // models run first, so the last jobs to finish are short ones.
  struct Job {
    int setting, split;
    uint64_t seed;
  };
  std::vector<Job> jobs;
  std::vector<long> job_size;
  for (int g = 0; g < static_cast<int>(grid.size()); ++g) {
    for (int s = 0; s < static_cast<int>(splits.size()); ++s) {
      for (int k = 0; k < std::max(options.seeds, 1); ++k) {
        jobs.push_back({g, s, options.fit.seed + static_cast<uint64_t>(k)});
        job_size.push_back(result.settings[g].parameters);
      }
    }
  }
  const std::vector<int> order = biggest_first(job_size);
  result.replicates.resize(jobs.size());
  std::mutex progress_mutex;
  int done = 0;
  parallel_for(static_cast<int>(jobs.size()), options.jobs, [&](int i) {
    const Job& job = jobs[order[i]];
    ReplicateScore r = fit_and_score(splits[job.split], grid[job.setting], options, job.seed);
    r.setting = job.setting;
    r.split = job.split;
    result.replicates[order[i]] = r;  // in (setting, split, seed) order
    std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (options.on_fit) options.on_fit(done, static_cast<int>(jobs.size()));
  });

  std::vector<long> complexity;
  for (SettingSummary& summary : result.settings) complexity.push_back(summary.parameters);
  for (int i = 0; i < kNumCriteria; ++i) {
    // Replicates are in (setting, split, seed) order, the same order within every setting.
    std::vector<std::vector<double>> paired(grid.size());
    for (const ReplicateScore& r : result.replicates) paired[r.setting].push_back(r.score[i]);
    std::vector<double> means, ses;
    for (int g = 0; g < static_cast<int>(grid.size()); ++g) {
      const MeanAndSe m = mean_and_se(paired[g]);
      SettingSummary& summary = result.settings[g];
      summary.replicates = m.count;
      summary.mean[i] = m.mean;
      summary.se[i] = m.se;
      means.push_back(m.mean);
      ses.push_back(m.se);
    }
    result.unpaired_choice[i] = one_standard_error_rule(means, ses, complexity, higher_is_better(static_cast<Criterion>(i)));
    result.choice[i] = paired_one_standard_error_rule(paired, complexity, higher_is_better(static_cast<Criterion>(i)));
  }
  return result;
}

}  // namespace switchdyn
