// Google Benchmark micro-benchmarks of the hot cost functions: one Evaluate with Jacobians of
// each ELBO cost at the workload shapes (K = 2, 5, 10), and the closed-form pieces of a round.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include <memory>
#include <random>
#include <vector>

#include "ceres_model/categorical_kl_cost.h"
#include "ceres_model/gaussian_kl_cost.h"
#include "ceres_model/reconstruction_cost.h"
#include "ceres_model/transition.h"
#include "datasets/motion_file.h"
#include "solvers/variational/elbo.h"
#include "solvers/variational/state_posterior.h"

namespace switchdyn {
namespace {

std::vector<double> random_vector(int n, std::mt19937_64* rng, double scale = 0.3) {
  std::normal_distribution<double> normal(0.0, scale);
  std::vector<double> v(n);
  for (double& x : v) x = normal(*rng);
  return v;
}

// Evaluates `cost` with every Jacobian requested, over the given parameter blocks.
void evaluate_loop(benchmark::State& state, const ceres::CostFunction& cost, std::vector<std::vector<double>>& blocks) {
  std::vector<const double*> params;
  std::vector<std::vector<double>> jac_storage;
  std::vector<double*> jacobians;
  for (size_t i = 0; i < blocks.size(); ++i) {
    params.push_back(blocks[i].data());
    jac_storage.emplace_back(cost.num_residuals() * cost.parameter_block_sizes()[i]);
  }
  for (auto& j : jac_storage) jacobians.push_back(j.data());
  std::vector<double> residuals(cost.num_residuals());
  for (auto _ : state) {
    cost.Evaluate(params.data(), residuals.data(), jacobians.data());
    benchmark::DoNotOptimize(residuals.data());
    benchmark::ClobberMemory();
  }
}

void BM_ReconstructionCost(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0)), n = 3;
  std::mt19937_64 rng(1);
  const std::vector<double> x = random_vector(n, &rng, 1.0);
  const double obs_sd = 0.1;
  ReconstructionCost cost(x.data(), n, k, nullptr, &obs_sd);
  std::vector<std::vector<double>> blocks = {random_vector(n * k + n, &rng), random_vector(k, &rng), random_vector(k, &rng)};
  evaluate_loop(state, cost, blocks);
}
BENCHMARK(BM_ReconstructionCost)->Arg(2)->Arg(5)->Arg(10);

void BM_TransitionKlCost(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  ModelConfig config;
  config.latent_dim = k;
  const TransitionLayout layout(config);
  std::mt19937_64 rng(2);
  const std::vector<double> eps1 = random_vector(k, &rng, 1.0), eps2 = random_vector(k, &rng, 1.0);
  const double weight = 0.7;
  TransitionKlCost cost(layout, {eps1.data(), eps2.data()}, &weight, 1.0);
  std::vector<std::vector<double>> blocks;
  for (int i = 0; i < 6; ++i) blocks.push_back(random_vector(k, &rng));
  blocks.push_back(random_vector(layout.size(), &rng));
  evaluate_loop(state, cost, blocks);
}
BENCHMARK(BM_TransitionKlCost)->Arg(2)->Arg(5)->Arg(10);

void BM_RecurrentStateKlCost(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0)), s = static_cast<int>(state.range(1));
  std::mt19937_64 rng(3);
  const std::vector<double> eps = random_vector(k, &rng, 1.0);
  std::vector<double> q(s, 1.0 / s);
  const double weight = 0.5;
  std::unique_ptr<ceres::CostFunction> cost(RecurrentStateKlCost::Create(s, k, eps.data(), q.data(), &weight, 1.0));
  std::vector<std::vector<double>> blocks = {random_vector(k, &rng), random_vector(k, &rng), random_vector(s * k, &rng),
                                             random_vector(s, &rng)};
  evaluate_loop(state, *cost, blocks);
}
BENCHMARK(BM_RecurrentStateKlCost)->Args({2, 2})->Args({5, 2})->Args({10, 4});

void BM_TransitionMoments(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  ModelConfig config;
  config.latent_dim = k;
  const TransitionLayout layout(config);
  std::mt19937_64 rng(4);
  const std::vector<double> w = random_vector(layout.size(), &rng), z1 = random_vector(k, &rng), z2 = random_vector(k, &rng);
  const double* lagged[2] = {z1.data(), z2.data()};
  std::vector<double> mean(k), log_sd(k);
  for (auto _ : state) {
    transition_moments(layout, w.data(), lagged, mean.data(), log_sd.data());
    benchmark::DoNotOptimize(mean.data());
  }
}
BENCHMARK(BM_TransitionMoments)->Arg(2)->Arg(5)->Arg(10);

// Reading motion files (the readers issue asks that a 5,000-frame C3D or AMC convert in well
// under a second): the shared reference files, skipped when they are absent.
static void BM_LoadMotionFile(benchmark::State& state, const std::string& relative, const std::string& skeleton) {
  const std::string root = SWITCHDYN_SHARED_DATASETS;
  if (!std::filesystem::exists(root + "/" + relative)) {
    state.SkipWithError(("not found: " + root + "/" + relative).c_str());
    return;
  }
  switchdyn::LoadOptions options;
  if (!skeleton.empty()) options.skeleton = root + "/" + skeleton;
  options.preprocess.fps = -1;  // every frame: the reader's own cost
  long frames = 0;
  for (auto _ : state) {
    const switchdyn::Sequence s = switchdyn::load_motion_file(root + "/" + relative, options);
    frames = s.num_frames();
    benchmark::DoNotOptimize(s.values.data());
  }
  state.counters["frames"] = static_cast<double>(frames);
}
BENCHMARK_CAPTURE(BM_LoadMotionFile, c3d_135_02, std::string("c3d/135_02.c3d"), std::string(""))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadMotionFile, amc_49_18, std::string("cmu_amc/49_18.amc"), std::string("cmu_amc/49.asf"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LoadMotionFile, bvh_64_29, std::string("cmu/64_29.bvh"), std::string(""))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace switchdyn

BENCHMARK_MAIN();
