// switchdyn_bench: fits the performance issue's workloads to convergence, runs test inference
// and prediction, and prints a Markdown table (median of --reps runs, each in its own process
// so that peak RSS is that run's own).
//
//   switchdyn_bench [--workloads salsa-sized,walking-sized,golf-sized,pendulum,cmu-walking,cmu-golf]
//                   [--threads 1,2] [--reps 3] [--scaling] [--scaling-only] [--max-rounds N] [--verbose]
//                   [--transition-frames N] [--min-state-weight W] [--prefit-rounds N] [--state-prior-sd SD]
//                   [--stop elbo|validation] [--states-from data|dynamics]  (FitOptions fields;
//                   default: theirs)
//                   [--seed N]  (of the fit and the test inference; default 0)
//                   [--breakdown]  (also a table of where each fit's time went inside Ceres)

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <sstream>
#include <string>
#include <vector>

#include "bench/workloads.h"
#include "solvers/runtime/allocator.h"
#include "solvers/infer/inference.h"

#ifndef SWITCHDYN_SHARED_DATASETS
#define SWITCHDYN_SHARED_DATASETS "../shared/datasets"
#endif

namespace switchdyn::bench {
namespace {

struct Measurement {
  double fit_wall = 0, fit_cpu = 0, infer_wall = 0, infer_cpu = 0;
  double rounds = 0, elbo = 0, elbo_per_entry = 0, nrmse_latent = 0, nrmse_carry = 0;
  double peak_rss_mb = 0;
  double frames = 0;
  switchdyn::SolverTimes fit_times;  // trivially copyable: the child writes it down a pipe
  bool ok = false;
};

double cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct RunSpec {
  std::string workload;
  int repeat = 1;
  int threads = 1;
  int max_rounds = 0;  // 0: the defaults
  bool verbose = false;
  int transition_frames = -1;     // < 0: the FitOptions default
  double min_state_weight = -1;   // < 0: the default
  uint64_t seed = 0;              // of the fit and the inference
  int prefit_rounds = -1;         // < 0: the FitOptions default
  double state_prior_sd = -1;     // < 0: the FitOptions default
  std::string stop;               // empty: the FitOptions default
  std::string states_from;        // empty: the FitOptions default
};

Workload make_workload(const RunSpec& spec) {
  const std::string shared = SWITCHDYN_SHARED_DATASETS;
  if (spec.workload == "pendulum") return pendulum_workload(shared);
  if (spec.workload == "cmu-walking") return cmu_walking_workload(shared);
  if (spec.workload == "cmu-golf") return cmu_golf_workload(shared);
  return synthetic_workload(shape_named(spec.workload), spec.repeat);
}

// Runs in the child process: data generation is outside the timed regions.
Measurement run_once(const RunSpec& spec) {
  Measurement m;
  const Workload w = make_workload(spec);
  if (w.train.empty()) return m;
  m.frames = static_cast<double>(w.train_frames());
  FitOptions fit;
  fit.num_threads = spec.threads;
  fit.seed = spec.seed;
  if (spec.prefit_rounds >= 0) fit.prefit_rounds = spec.prefit_rounds;
  if (spec.transition_frames >= 0) fit.transition_frames = spec.transition_frames;
  if (spec.min_state_weight >= 0) fit.min_state_weight = spec.min_state_weight;
  if (spec.state_prior_sd >= 0) fit.state_prior_sd = spec.state_prior_sd;
  if (!spec.stop.empty()) fit.stop = parse_stop_rule(spec.stop);
  if (!spec.states_from.empty()) fit.states_from = parse_state_source(spec.states_from);
  if (spec.max_rounds > 0) fit.max_rounds = spec.max_rounds, fit.min_rounds = std::min(fit.min_rounds, spec.max_rounds);
  if (spec.verbose) {
    fit.on_round = [](int round, const ElboTerms& terms, double seconds) {
      std::fprintf(stderr, "  round %3d %7.3f s ELBO/entry %.6f\n", round, seconds, terms.elbo_per_entry());
    };
  }
  double wall = wall_seconds(), cpu = cpu_seconds();
  const FitResult result = fit_model(w.train, w.config, fit);
  m.fit_wall = wall_seconds() - wall;
  m.fit_cpu = cpu_seconds() - cpu;
  m.rounds = result.report.rounds;
  m.fit_times = result.report.solver_times;
  m.elbo = result.report.final_terms.elbo();
  m.elbo_per_entry = result.report.final_terms.elbo_per_entry();
  InferOptions infer;
  infer.num_threads = spec.threads;
  infer.seed = spec.seed;
  if (spec.min_state_weight >= 0) infer.min_state_weight = spec.min_state_weight;
  wall = wall_seconds(), cpu = cpu_seconds();
  const InferenceRun run = run_inference(result.model, w.test, PredictionProtocol::kSmoothed, infer, Predictor::kResidualCarry);
  m.infer_wall = wall_seconds() - wall;
  m.infer_cpu = cpu_seconds() - cpu;
  m.nrmse_latent = run.latent_prediction_error.nrmse_percent();
  m.nrmse_carry = run.carry_prediction_error.nrmse_percent();
  m.ok = true;
  return m;
}

// Forks, runs, and reads the child's result and its peak RSS (wait4).
Measurement run_in_child(const RunSpec& spec) {
  int fds[2];
  if (pipe(fds) != 0) std::abort();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    Measurement m;
    try {
      m = run_once(spec);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", spec.workload.c_str(), e.what());
    }
    if (write(fds[1], &m, sizeof m) != static_cast<ssize_t>(sizeof m)) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  Measurement m;
  const ssize_t got = read(fds[0], &m, sizeof m);
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (got != static_cast<ssize_t>(sizeof m)) return Measurement{};
  m.peak_rss_mb = usage.ru_maxrss / 1024.0;
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Median of each timing and of RSS; the quality figures are those of the median-time run.
Measurement median_of(const std::vector<Measurement>& runs) {
  std::vector<double> fw, fc, iw, ic, rss;
  for (const auto& r : runs) {
    fw.push_back(r.fit_wall), fc.push_back(r.fit_cpu), iw.push_back(r.infer_wall), ic.push_back(r.infer_cpu);
    rss.push_back(r.peak_rss_mb);
  }
  Measurement m = runs.front();
  for (const auto& r : runs) {
    if (r.fit_wall == median(fw)) m = r;
  }
  m.fit_wall = median(fw), m.fit_cpu = median(fc), m.infer_wall = median(iw), m.infer_cpu = median(ic);
  m.peak_rss_mb = median(rss);
  return m;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

void print_header(bool scaling) {
  std::printf("| workload | train frames | threads | fit wall s | fit CPU s | rounds | infer+predict wall s | "
              "infer+predict CPU s | peak RSS MB | final ELBO | ELBO/entry | test NRMSE %% (latent) | "
              "test NRMSE %% (residual-carry) |%s\n",
              scaling ? " time vs x1 | RSS vs x1 |" : "");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|%s\n", scaling ? "---:|---:|" : "");
}

void print_row(const std::string& name, int threads, const Measurement& m, const Measurement* base) {
  std::printf("| %s | %.0f | %d | %.3f | %.3f | %.0f | %.3f | %.3f | %.0f | %.6g | %.4f | %.3f | %.3f |", name.c_str(), m.frames,
              threads, m.fit_wall, m.fit_cpu, m.rounds, m.infer_wall, m.infer_cpu, m.peak_rss_mb, m.elbo, m.elbo_per_entry,
              m.nrmse_latent, m.nrmse_carry);
  if (base) std::printf(" %.2f | %.2f |", m.fit_wall / base->fit_wall, m.peak_rss_mb / base->peak_rss_mb);
  std::printf("\n");
  std::fflush(stdout);
}

void print_breakdown_header() {
  std::printf("| workload | threads | fit CPU s | variational solves | LM iterations | linear solver s | Jacobians s | "
              "residuals s | rest of the solves s | generative solves | LM iterations | linear solver s | Jacobians s | "
              "residuals s | rest of the solves s | outside the solves s |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
}

void print_solve_columns(const switchdyn::SolveTimes& t) {
  const double rest = t.total - t.linear_solver - t.jacobian_evaluation - t.residual_evaluation;
  std::printf(" %d | %d | %.2f | %.2f | %.2f | %.2f |", t.solves, t.iterations, t.linear_solver, t.jacobian_evaluation,
              t.residual_evaluation, rest);
}

// Thread-seconds inside ceres::Solve by kind (the joint strategy's solves, not used by the
// defaults, count as generative), and the fit's CPU time outside them.
void print_breakdown_row(const std::string& name, int threads, const Measurement& m) {
  switchdyn::SolveTimes generative = m.fit_times.generative;
  generative += m.fit_times.joint;
  std::printf("| %s | %d | %.2f |", name.c_str(), threads, m.fit_cpu);
  print_solve_columns(m.fit_times.variational);
  print_solve_columns(generative);
  std::printf(" %.2f |\n", m.fit_cpu - m.fit_times.variational.total - generative.total);
  std::fflush(stdout);
}

std::string display_name(const std::string& workload) {
  if (workload == "cmu-walking") return "CMU 35 walk+run (real)";
  if (workload == "cmu-golf") return "CMU 64_29 golf (real)";
  if (workload == "pendulum") return "pendulum (real)";
  return workload + " (synthetic)";
}

RunSpec with_shape(RunSpec spec, const std::string& workload, int repeat, int threads) {
  spec.workload = workload;
  spec.repeat = repeat;
  spec.threads = threads;
  return spec;
}

// The runs of `reps` repetitions that completed.
std::vector<Measurement> successful_runs(const RunSpec& spec, int reps) {
  std::vector<Measurement> runs;
  for (int r = 0; r < reps; ++r) {
    const Measurement m = run_in_child(spec);
    if (m.ok) runs.push_back(m);
  }
  return runs;
}

}  // namespace
}  // namespace switchdyn::bench

int main(int argc, char** argv) {
  using namespace switchdyn::bench;
  switchdyn::retain_freed_memory();  // solvers/runtime/allocator.h: every solve reallocates
  std::vector<std::string> workloads = {"pendulum", "walking-sized", "salsa-sized", "golf-sized", "cmu-walking", "cmu-golf"};
  std::vector<int> threads = {1, 2};
  int reps = 3;
  RunSpec settings;  // the options every run shares; workload, repeat and threads set per run
  bool scaling = false, table = true, breakdown = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--workloads") {
      workloads = split(value());
    } else if (a == "--threads") {
      threads.clear();
      for (const auto& t : split(value())) threads.push_back(std::atoi(t.c_str()));
    } else if (a == "--reps") {
      reps = std::max(1, std::atoi(value().c_str()));
    } else if (a == "--max-rounds") {
      settings.max_rounds = std::atoi(value().c_str());
    } else if (a == "--transition-frames") {
      settings.transition_frames = std::atoi(value().c_str());
    } else if (a == "--min-state-weight") {
      settings.min_state_weight = std::atof(value().c_str());
    } else if (a == "--state-prior-sd") {
      settings.state_prior_sd = std::atof(value().c_str());
    } else if (a == "--prefit-rounds") {
      settings.prefit_rounds = std::atoi(value().c_str());
    } else if (a == "--stop") {
      settings.stop = value();
      try {
        switchdyn::parse_stop_rule(settings.stop);  // an unknown rule fails here, before any run
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
      }
    } else if (a == "--states-from") {
      settings.states_from = value();
      try {
        switchdyn::parse_state_source(settings.states_from);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
      }
    } else if (a == "--seed") {
      settings.seed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--scaling") {
      scaling = true;
    } else if (a == "--scaling-only") {
      scaling = true, table = false;
    } else if (a == "--verbose") {
      settings.verbose = true;
    } else if (a == "--breakdown") {
      breakdown = true;
    } else {
      std::fprintf(stderr, "usage: %s [--workloads a,b] [--threads 1,2] [--reps N] [--scaling|--scaling-only] "
                   "[--max-rounds N] [--transition-frames N] [--min-state-weight W] [--prefit-rounds N] [--state-prior-sd SD] [--stop elbo|validation] [--states-from data|dynamics] [--seed N] [--verbose] [--breakdown]\nunknown argument '%s'\n",
                   argv[0], a.c_str());
      return 2;
    }
  }
  std::string command = "switchdyn_bench";
  for (int i = 1; i < argc; ++i) command += std::string(" ") + argv[i];
  std::printf("Command: `%s` (median of %d runs each; seed %llu; defaults of FitOptions/InferOptions)\n\n", command.c_str(), reps,
              static_cast<unsigned long long>(settings.seed));
  if (table) {
    print_header(false);
    struct Row {
      std::string name;
      int threads;
      Measurement m;
    };
    std::vector<Row> rows;
    for (const std::string& name : workloads) {
      for (int t : threads) {
        const std::vector<Measurement> runs = successful_runs(with_shape(settings, name, 1, t), reps);
        if (runs.empty()) continue;
        rows.push_back({display_name(name), t, median_of(runs)});
        print_row(rows.back().name, t, rows.back().m, nullptr);
      }
    }
    if (breakdown) {
      std::printf("\nWhere the fit's time went (the median-time run's; thread-seconds from Ceres' solve summaries)\n\n");
      print_breakdown_header();
      for (const Row& row : rows) print_breakdown_row(row.name, row.threads, row.m);
    }
  }
  if (scaling) {
    std::printf("\nScaling: walking-sized with x1, x4, x16 the sequences (frames), %d threads\n\n", threads.back());
    print_header(true);
    Measurement base;
    for (int repeat : {1, 4, 16}) {
      const std::vector<Measurement> runs = successful_runs(with_shape(settings, "walking-sized", repeat, threads.back()), reps);
      if (runs.empty()) continue;
      const Measurement m = median_of(runs);
      if (repeat == 1) base = m;
      print_row("walking-sized x" + std::to_string(repeat) + " (synthetic)", threads.back(), m, &base);
    }
  }
  return 0;
}
