#include "solvers/train/rounds.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "datasets/errors.h"
#include "solvers/infer/predict.h"
#include "solvers/runtime/parallel.h"
#include "solvers/train/round_solver.h"
#include "solvers/train/stop_rules.h"
#include "solvers/variational/elbo.h"
#include "solvers/variational/elbo_problem.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {
namespace {

using Clock = std::chrono::steady_clock;

void update_observation_noise(const std::vector<const RowMatrix*>& data, const std::vector<VariationalParams>& q,
                              double floor, GenerativeParams* params) {
  const Eigen::MatrixXd w = params->emission_matrix();
  const Eigen::VectorXd b = params->emission_bias();
  double sum = 0.0;
  long count = 0;
  for (size_t n = 0; n < data.size(); ++n) {
    const RowMatrix recon = (q[n].mean * w.transpose()).rowwise() + b.transpose();
    const RowMatrix spread = (2.0 * q[n].log_sd.array()).exp().matrix() * w.array().square().matrix().transpose();
    for (long t = 0; t < data[n]->rows(); ++t) {
      for (int c = 0; c < params->num_channels; ++c) {
        const double x = (*data[n])(t, c);
        if (std::isnan(x)) continue;
        sum += (x - recon(t, c)) * (x - recon(t, c)) + spread(t, c);
        ++count;
      }
    }
  }
  params->obs_sd = std::max(std::sqrt(sum / std::max<long>(count, 1)), floor);
}

// Each sequence's ELBO terms, from the rank that evaluated them to every other (the entry count
// travels as a double: exact below 2^53).
void share_terms(const ProcessGroup& group, const std::vector<int>& owner, std::vector<ElboTerms>* parts) {
  constexpr int kValues = 4;
  std::vector<double> values(kValues * parts->size());
  for (size_t n = 0; n < parts->size(); ++n) {
    const ElboTerms& p = (*parts)[n];
    values[kValues * n] = p.reconstruction;
    values[kValues * n + 1] = p.categorical_kl;
    values[kValues * n + 2] = p.gaussian_kl;
    values[kValues * n + 3] = static_cast<double>(p.observed);
  }
  share_by_owner(group, owner, [&](int n) { return std::vector<ValueSpan>{{&values[kValues * n], kValues}}; });
  for (size_t n = 0; n < parts->size(); ++n) {
    ElboTerms& p = (*parts)[n];
    p.reconstruction = values[kValues * n];
    p.categorical_kl = values[kValues * n + 1];
    p.gaussian_kl = values[kValues * n + 2];
    p.observed = static_cast<long>(values[kValues * n + 3]);
  }
}

}  // namespace

FitReport run_rounds(const std::vector<const RowMatrix*>& data, const std::vector<RangeOfFrames>& ranges,
                     const RoundSettings& settings, std::mt19937_64* rng, GenerativeParams* params,
                     std::vector<VariationalParams>* posteriors) {
  const auto start = Clock::now();
  const int k = params->config.latent_dim;
  std::vector<RowMatrix> noise;
  std::vector<SequenceTerms> terms;
  for (size_t n = 0; n < data.size(); ++n) noise.push_back(RowMatrix::Zero(data[n]->rows(), k));
  for (size_t n = 0; n < data.size(); ++n) {
    // The switching terms take pointers into q(s_t | s_{t-1}): allocated before they are built.
    if (settings.state_posterior == StatePosterior::kChain) prepare_state_transition(&(*posteriors)[n]);
    terms.push_back({data[n], &(*posteriors)[n], &noise[n], ranges[n].first_free, ranges[n].end});
  }
  // The joint strategy keeps one problem over everything; otherwise the split problems.
  const bool joint = settings.train && settings.strategy == SolveStrategy::kJoint;
  std::unique_ptr<ElboProblem> elbo;
  std::unique_ptr<SplitSolver> split;
  if (joint) {
    elbo = std::make_unique<ElboProblem>(params, terms, elbo_problem_options(settings));
  } else {
    split = std::make_unique<SplitSolver>(params, terms, settings);
  }
  std::vector<long> frames;
  for (const RowMatrix* x : data) frames.push_back(x->rows());
  const std::vector<int> order = biggest_first(frames);
  const int num_sequences = static_cast<int>(data.size());

  std::normal_distribution<double> normal(0.0, 1.0);
  SolverTimes joint_times;  // of the joint problem's solves (the split solver keeps its own)
  auto solver_times = [&]() { return split ? split->times() : joint_times; };
  auto update_states = [&](bool at_means, bool update_q = true) {
    // The noise is drawn in sequence order, so a fit does not depend on the thread count.
    for (size_t n = 0; n < data.size(); ++n) {
      const auto& range = ranges[n];
      for (int t = range.first_free; t < range.end; ++t) {
        for (int i = 0; i < k; ++i) noise[n](t, i) = at_means ? 0.0 : normal(*rng);
      }
    }
    if (!update_q) return;
    parallel_for(num_sequences, settings.num_threads, [&](int i) {
      const int n = order[i];
      const RowMatrix z = sample_latents((*posteriors)[n], noise[n]);
      update_state_posteriors(settings.state_posterior, *params, z, &(*posteriors)[n], ranges[n].first_free,
                              ranges[n].end);
    });
  };
  auto evaluate = [&]() {
    std::vector<ElboTerms> parts(data.size());
    // Under MPI each rank evaluates the sequences it solves; the terms are then shared and
    // summed in sequence order on every rank, as one process sums them.
    const ProcessGroup* group = split ? settings.processes : nullptr;
    const int rank = group ? group->rank() : 0;
    parallel_for(num_sequences, settings.num_threads, [&](int i) {
      const int n = order[i];
      if (group && split->owner()[n] != rank) return;
      const RowMatrix z = sample_latents((*posteriors)[n], noise[n]);
      parts[n] = evaluate_elbo(*params, *data[n], (*posteriors)[n], z, ranges[n].first_free, ranges[n].end);
    });
    if (group) share_terms(*group, split->owner(), &parts);
    ElboTerms total;
    for (const ElboTerms& part : parts) total += part;
    return total;
  };
  auto solve_variational = [&](SolveMemory* memory) {
    if (split) {
      split->solve_variational();
      return;
    }
    elbo->hold_generative(true);
    solve_part(&elbo->problem(), settings, &memory->variational, &joint_times.variational);
    elbo->hold_generative(false);
  };
  auto solve = [&](SolveMemory* memory) {
    if (split) {
      split->solve_variational();
      if (settings.train) split->solve_generative(rng);
      return;
    }
    solve_part(&elbo->problem(), settings, &memory->variational, &joint_times.joint);
  };

  FitReport report;
  SolveMemory memory;
  // Every trust-region radius of this run (the shared two, then the split problems'), what a
  // rollback restores with the parameters.
  auto radii = [&]() {
    std::vector<double> out = {memory.variational.radius(), memory.generative.radius()};
    if (split) for (double r : split->radii()) out.push_back(r);
    return out;
  };
  auto set_radii = [&](std::vector<double> r, double scale) {
    for (double& x : r) x *= scale;
    memory.variational.set_radius(r[0]);
    memory.generative.set_radius(r[1]);
    if (split) split->set_radii(r, 2);
  };
  GenerativeParams last_good_params = *params;
  std::vector<VariationalParams> last_good_posteriors = *posteriors;
  std::vector<double> last_good_radii = radii();
  constexpr int kMaxConsecutiveFailures = 5;
  int failures = 0, non_finite_failures = 0;
  int first_round = 1;
  double seconds_before = 0.0;  // of the rounds before a resumed checkpoint
  if (settings.resume) {
    // Continue a checkpoint: its rounds, counters, random streams and trust regions (the
    // parameters and posteriors are already in place).
    const FitCheckpoint& cp = *settings.resume;
    report.history = cp.history;
    report.rounds = cp.history.empty() ? 0 : cp.history.back().round;
    seconds_before = cp.history.empty() ? 0.0 : cp.history.back().seconds;
    first_round = cp.next_round;
    failures = cp.failures;
    std::istringstream state(cp.rng_state);
    state >> *rng >> normal;
    if (!state) throw InputError("--resume: the checkpoint's random-number state cannot be read");
    const bool radii_ok = cp.trust_radii.size() >= 2 && (!split || split->set_radii(cp.trust_radii, 2)) &&
                          (split || cp.trust_radii.size() == 2);
    if (!radii_ok) throw InputError("--resume: the checkpoint's trust regions do not fit this problem (other data or options?)");
    memory.variational.set_radius(cp.trust_radii[0]);
    memory.generative.set_radius(cp.trust_radii[1]);
    last_good_radii = cp.last_good_radii.size() == cp.trust_radii.size() ? cp.last_good_radii : radii();
  }
  // After round `round`: a checkpoint when one is due or the run was interrupted.
  auto checkpoint = [&](int round) {
    // Every rank stops after the same round, whichever of them the signal reached.
    bool interrupted = settings.interrupt && *settings.interrupt;
    if (settings.interrupt && settings.processes) interrupted = settings.processes->any(interrupted);
    const bool due = settings.checkpoint_every > 0 && (round + settings.round_offset) % settings.checkpoint_every == 0;
    if (!settings.save_checkpoint || (!interrupted && !due)) return;
    FitCheckpoint cp;
    cp.model.params = *params;
    cp.posteriors = *posteriors;
    cp.history = report.history;
    cp.next_round = round + 1;
    cp.failures = failures;
    std::ostringstream state;
    state << *rng << ' ' << normal;
    cp.rng_state = state.str();
    cp.trust_radii = radii();
    cp.last_good_radii = last_good_radii;
    cp.transition_prior_centre = settings.transition_prior_centre;
    settings.save_checkpoint(cp);
    if (interrupted) throw FitInterrupted("interrupted after round " + std::to_string(round), round);
  };
  for (int round = first_round; round <= settings.max_rounds; ++round) {
    // Warm-up: while the per-state networks specialise on the initial assignment, q(s) stays;
    // updated from the first round, a flexible network per state can learn to follow every
    // regime, and the states then drift into an arbitrary split.
    update_states(false, !(settings.train && round <= settings.state_warmup_rounds));
    solve(&memory);
    if (settings.train) update_observation_noise(data, *posteriors, settings.min_obs_sd, params);
    const ElboTerms terms_now = evaluate();
    const bool finite = std::isfinite(terms_now.elbo());
    if (!finite || collapsed(report.history, settings.elbo_before, terms_now)) {
      // Numerical safety: roll back to the last good round and try again with fresh noise and
      // smaller trust regions (the same radii can take the same overlong step again, round
      // after round).
      *params = last_good_params;
      *posteriors = last_good_posteriors;
      ++failures;
      if (!finite) ++non_finite_failures;
      set_radii(last_good_radii, std::pow(kRollbackRadiusScale, failures));
      // Inference whose retries all fell far but stayed finite keeps the last good round's
      // posterior, which is as good as the rounds got (a short filtered window with sampled
      // reconstruction did so at its first frames).
      if (failures >= kMaxConsecutiveFailures && !settings.train && non_finite_failures == 0 && !report.history.empty()) {
        report.stop_reason = "stopped at round " + std::to_string(report.rounds) + ": the next " + std::to_string(failures) +
                             " tries collapsed";
        break;
      }
      if (failures >= kMaxConsecutiveFailures) {
        // Stop with the last good round's model rather than lose the work done.
        report.numerical_failure = true;
        report.stop_reason = "the ELBO became non-finite or collapsed in " + std::to_string(failures) +
                             " consecutive rounds (up to round " + std::to_string(round + settings.round_offset) + ")";
        if (!settings.train) break;  // inference reports it as an error (infer_posteriors)
        report.stop_reason += "; the model is that of round " + std::to_string(report.rounds + settings.round_offset) +
                              ", the last good one; try a larger --min-obs-sd or a smaller --latent";
        break;
      }
      checkpoint(round);
      continue;
    }
    failures = non_finite_failures = 0;
    last_good_params = *params;
    last_good_posteriors = *posteriors;
    last_good_radii = radii();
    const double seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
    report.history.push_back({round, terms_now, params->obs_sd, seconds});
    report.rounds = round;
    if (settings.on_round) settings.on_round(round + settings.round_offset, terms_now, seconds + settings.seconds_offset);
    if (settings.on_model) settings.on_model(round, *params);
    if (converged(report.history, settings)) {
      report.converged = true;
      break;
    }
    checkpoint(round);
  }
  if (report.numerical_failure) {
    report.final_terms = report.history.empty() ? ElboTerms{} : report.history.back().terms;
    report.seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
    report.solver_times = solver_times();
    return report;  // the polish below would start from the same unstable point
  }
  // Polish at the posterior means: one more variational solve with the noise at zero, so the
  // reported latents do not carry the jitter of the last draw; then q(s) and the ELBO there.
  update_states(true);
  solve_variational(&memory);
  update_states(true);
  report.final_terms = evaluate();
  report.seconds = seconds_before + std::chrono::duration<double>(Clock::now() - start).count();
  report.solver_times = solver_times();
  return report;
}

std::vector<const RowMatrix*> pointers(const std::vector<RowMatrix>& data) {
  std::vector<const RowMatrix*> out;
  for (const auto& x : data) out.push_back(&x);
  return out;
}

}  // namespace switchdyn
