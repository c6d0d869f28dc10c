#include "tools/analysis_commands.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <utility>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "datasets/json_output.h"
#include "datasets/output_folder.h"
#include "solvers/infer/apply_model.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/evaluate/fill_combination.h"
#include "solvers/evaluate/marker_fills.h"
#include "datasets/preprocess.h"
#include "solvers/infer/generate.h"
#include "solvers/infer/inference.h"
#include "solvers/model/model_io.h"
#include "solvers/infer/segment.h"
#include "solvers/model/value_range.h"
#include "tools/analysis_options.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/fit_arguments.h"
#include "tools/state_usage.h"
#include "tools/label_report.h"

namespace switchdyn {
namespace fs = std::filesystem;
namespace {

// A model command's options: its own, the data options, and --model, --seed, --threads.
std::set<std::string> valued(std::set<std::string> own) {
  own.insert("--model");
  own.insert(model_command_options().begin(), model_command_options().end());
  return with_data_options(std::move(own));
}

// --quiet: only errors are printed (the summaries on stdout are left out).
std::set<std::string> flags(std::set<std::string> own) {
  own.insert("--quiet");
  return with_data_flags(std::move(own));
}

// Model, data at the model's frame rate, and the data's posteriors.
struct ModelAndData {
  Model model;
  LoadedData data;
  std::vector<RowMatrix> normalised;
  std::vector<VariationalParams> posteriors;
};

// The model and the data at its frame rate, normalised; no posteriors yet.
ModelAndData load_for_model(const Arguments& a) {
  ModelAndData m;
  m.model = load_model(a.text("--model"));
  m.data = load_data(a, m.model.frame_rate);
  require_distinct_names(m.data);
  m.normalised = normalise_for_model(m.model, m.data.sequences);
  return m;
}

ModelAndData load_and_infer(const Arguments& a) {
  ModelAndData m = load_for_model(a);
  m.posteriors = infer_posteriors(m.model, m.normalised, infer_options_from(a));
  return m;
}

// Frames per second of the data as the model sees it: the model's, else the sequences' when
// they all agree; 0 when unknown (a CSV has no frame rate).
double data_frame_rate(const ModelAndData& m) {
  if (m.model.frame_rate > 0) return m.model.frame_rate;
  const double first = m.data.sequences.front().frame_rate;
  for (const Sequence& s : m.data.sequences) {
    if (s.frame_rate != first) return 0.0;
  }
  return first > 0 ? first : 0.0;
}

std::string sequence_folder(const std::string& out, const std::string& name) {
  const std::string folder = (fs::path(out) / name).string();
  fs::create_directories(folder);
  return folder;
}

void write_segments(const std::string& path, const std::vector<Segment>& segments) {
  RowMatrix table(static_cast<long>(segments.size()), 5);
  for (size_t i = 0; i < segments.size(); ++i) {
    const Segment& s = segments[i];
    table.row(static_cast<long>(i)) << s.start, s.end, s.state, s.mean_posterior, s.duration();
  }
  write_csv(path, {"start", "end", "state", "mean_posterior", "duration"}, table);
}

// frame_rate 0 (unknown) leaves the seconds column empty. New columns go last: readers of the
// older four-column file keep working.
void write_summary(const std::string& path, const std::vector<StateSummary>& summary, double frame_rate) {
  RowMatrix table(static_cast<long>(summary.size()), 6);
  const double seconds_per_frame = frame_rate > 0 ? 1.0 / frame_rate : std::nan("");
  for (size_t i = 0; i < summary.size(); ++i) {
    const StateSummary& s = summary[i];
    table.row(static_cast<long>(i)) << s.state, s.share, s.mean_duration, s.visits, s.median_duration,
        s.median_duration * seconds_per_frame;
  }
  write_csv(path, {"state", "share", "mean_duration", "visits", "median_duration", "median_duration_s"}, table);
}

void write_state_table(const std::string& path, const std::vector<int>& states, const RowMatrix& state_prob) {
  std::vector<std::string> header{"frame", "state"};
  for (long k = 0; k < state_prob.cols(); ++k) header.push_back("p_state" + std::to_string(k));
  RowMatrix table(state_prob.rows(), state_prob.cols() + 2);
  for (long t = 0; t < state_prob.rows(); ++t) {
    table(t, 0) = static_cast<double>(t);
    table(t, 1) = states[t];
    table.row(t).tail(state_prob.cols()) = state_prob.row(t);
  }
  write_csv(path, header, table);
}

std::string path_stem(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / p.stem()).string();
}

}  // namespace

int run_segment(const std::vector<std::string>& args) {
  std::set<std::string> own = segment_options();
  own.insert({"--out", "--labels", "--boundary-tolerance", "--boundary-tolerance-frames"});
  const Arguments a(args, valued(own), flags({}));
  const std::string out = a.text("--out");
  const SegmentSettings settings = segment_settings_from(a);
  const std::string method = settings.viterbi ? "viterbi" : "marginal";
  const int min_duration = settings.min_duration;
  if (!a.has("--labels") && (a.has("--boundary-tolerance") || a.has("--boundary-tolerance-frames"))) {
    throw UsageError("--boundary-tolerance scores state changes against labels: give --labels FILE|DIR");
  }
  StagedFolder staged(out, "--out");  // before the inference: an unwritable --out fails at once
  ModelAndData m = load_for_model(a);
  const double frame_rate = data_frame_rate(m);
  // Labels are read and checked against the data before the inference, so that a bad file
  // fails at once and nothing is written.
  SequenceLabels labels;
  int tolerance_frames = 0;
  if (a.has("--labels")) {
    labels = read_labels_option(a, m.data.sequences);
    tolerance_frames = boundary_tolerance_frames(a, frame_rate);
  }
  m.posteriors = infer_posteriors(m.model, m.normalised, infer_options_from(a));
  const int num_states = m.model.config().num_states;
  std::vector<std::vector<Segment>> all;
  std::vector<std::vector<int>> all_states;
  std::vector<std::string> names;
  for (size_t n = 0; n < m.posteriors.size(); ++n) {
    const VariationalParams& q = m.posteriors[n];
    std::vector<int> states = segment_states(m.model, q, settings.viterbi, min_duration);
    const std::vector<Segment> segments = segments_from_states(states, q.state_prob);
    const std::string& name = m.data.sequences[n].name;
    const std::string folder = sequence_folder(staged.path(), name);
    write_state_table(folder + "/states.csv", states, q.state_prob);
    write_segments(folder + "/segments.csv", segments);
    write_summary(folder + "/state_summary.csv", summarize_segments({segments}, num_states), frame_rate);
    if (!a.has("--quiet")) std::printf("%s: %zu segments over %d frames\n", name.c_str(), segments.size(), q.num_frames());
    all.push_back(segments);
    all_states.push_back(std::move(states));
    names.push_back(name);
  }
  const std::vector<StateSummary> summary = summarize_segments(all, num_states);
  write_summary((fs::path(staged.path()) / "state_summary.csv").string(), summary, frame_rate);
  LabelReport report;
  if (a.has("--labels")) {
    report = score_label_report(all_states, labels, names, num_states, tolerance_frames, frame_rate);
    write_label_report(staged.path(), report);
  }
  staged.commit();
  if (a.has("--quiet")) return 0;
  print_state_summary(summary, frame_rate);
  if (a.has("--labels")) print_label_report(report);
  std::printf("outputs written to %s (%s states, minimum duration %d)\n", out.c_str(), method.c_str(), min_duration);
  return 0;
}

int run_generate(const std::vector<std::string>& args) {
  std::set<std::string> own = generate_options();
  own.insert("--out");
  const Arguments a(args, valued(own), flags({}));
  const std::string out = a.text("--out");
  check_output_file(out, "--out");
  const ModelAndData m = load_and_infer(a);
  if (m.data.sequences.size() != 1) throw UsageError("--data must name one seed sequence, got " +
                                                     std::to_string(m.data.sequences.size()));
  const ModelConfig& c = m.model.config();
  const GenerateOptions o = generate_options_from(a, c);
  const int lag = c.max_lag();
  const GeneratedFrames paths = generate_from(m.model, m.posteriors.front(), o);
  const std::vector<std::string>& columns = m.model.columns;
  write_csv(out, columns, paths.frames);
  RowMatrix states(o.steps, 2 + o.samples);
  for (int t = 0; t < o.steps; ++t) {
    states(t, 0) = t;
    states(t, 1) = paths.states[t];
    for (int i = 0; i < o.samples; ++i) states(t, 2 + i) = paths.sample_states[i][t];
  }
  std::vector<std::string> header{"step", "state"};
  for (int i = 0; i < o.samples; ++i) {
    header.push_back("sample" + std::to_string(i) + "_state");
    write_csv(path_stem(out) + ".sample" + std::to_string(i) + ".csv", columns, paths.samples[i]);
  }
  write_csv(path_stem(out) + ".states.csv", header, states);
  if (a.has("--quiet")) return 0;
  std::printf("generated %d steps (%s) from the first %d frames of %s: %s", o.steps,
              o.fixed_state >= 0 ? ("state " + std::to_string(o.fixed_state) + " held").c_str() : "states switching",
              lag, m.data.sequences.front().name.c_str(), out.c_str());
  if (o.samples) std::printf(" and %d sampled paths %s.sampleN.csv", o.samples, path_stem(out).c_str());
  std::printf("\n");
  return 0;
}

int run_forecast(const std::vector<std::string>& args) {
  std::set<std::string> own = forecast_options();
  own.insert("--out");
  const Arguments a(args, valued(own), flags({}));
  const std::string out = a.text("--out");
  const ForecastSettings settings = forecast_settings_from(a);
  const int samples = settings.samples, holdout = settings.holdout, steps = settings.steps;
  const Model model = load_model(a.text("--model"));
  const LoadedData data = load_data(a, model.frame_rate);
  require_distinct_names(data);
  StagedFolder staged(out, "--out");
  const int lag = model.config().max_lag();
  ErrorSums model_error, persistence_error, velocity_error;
  CalibrationSums calibration;
  for (const Sequence& full : data.sequences) {
    const Sequence context = forecast_context(full, holdout, lag);
    const std::vector<RowMatrix> x = normalise_for_model(model, {context});
    const VariationalParams q = infer_posteriors(model, x, infer_options_from(a)).front();
    const FrameForecast f = forecast_after(model, x[0], q, steps, samples, settings.seed);
    const std::string folder = sequence_folder(staged.path(), full.name);
    const RowMatrix& forecast_mean = f.mean;
    const RowMatrix& forecast_sd = f.sd;
    write_csv(folder + "/forecast.csv", model.columns, forecast_mean);
    write_csv(folder + "/forecast_sd.csv", model.columns, forecast_sd);
    if (holdout > 0) {
      const RowMatrix truth = full.values.bottomRows(holdout).topRows(std::min(steps, holdout));
      RowMatrix persistence(truth.rows(), truth.cols());
      const RowMatrix filled = fill_linear(context.values);  // last value of each channel, held
      for (long t = 0; t < truth.rows(); ++t) persistence.row(t) = filled.row(filled.rows() - 1);
      // Constant velocity: the context's last two observed values of each channel extrapolated
      // (constant_velocity_forecast over the context followed by unobserved rows).
      RowMatrix padded = RowMatrix::Constant(context.values.rows() + truth.rows(), truth.cols(), std::nan(""));
      padded.topRows(context.values.rows()) = context.values;
      const RowMatrix velocity = constant_velocity_forecast(padded).bottomRows(truth.rows());
      model_error += error_sums(truth, forecast_mean.topRows(truth.rows()));
      persistence_error += error_sums(truth, persistence);
      velocity_error += error_sums(truth, velocity);
      calibration += calibration_sums(truth, forecast_mean.topRows(truth.rows()), forecast_sd.topRows(truth.rows()), 0);
    }
  }
  if (!a.has("--quiet")) std::printf("forecast %d steps ahead of %zu sequences (%d sampled paths) to %s\n", steps, data.sequences.size(), samples,
              out.c_str());
  if (holdout > 0) {
    if (!a.has("--quiet")) std::printf("held-out last %d frames: forecast NRMSE %.3f%%, persistence (last frame held) %.3f%%, constant "
                "velocity (last change extrapolated) %.3f%%; %.1f%% of the entries within +-1.96 sd, rms standardised "
                "error %.2f\n",
                holdout, model_error.nrmse_percent(), persistence_error.nrmse_percent(), velocity_error.nrmse_percent(),
                100.0 * calibration.coverage_95(), calibration.z_rms());
    const Json json = {{"holdout", holdout},
                       {"steps", steps},
                       {"forecast_nrmse", model_error.nrmse_percent()},
                       {"persistence_nrmse", persistence_error.nrmse_percent()},
                       {"constant_velocity_nrmse", velocity_error.nrmse_percent()},
                       {"forecast_coverage_95", calibration.coverage_95()},
                       {"forecast_z_rms", calibration.z_rms()}};
    write_file_atomically((fs::path(staged.path()) / "metrics.json").string(), json_text(json));
  }
  staged.commit();
  return 0;
}

int run_impute(const std::vector<std::string>& args) {
  std::set<std::string> own = impute_options();
  own.insert("--out");
  const Arguments a(args, valued(own), flags({}));
  const std::string out = a.text("--out");
  const Imputer imputer = imputer_from(a);
  const std::string imputer_name = to_string(imputer);
  StagedFolder staged(out, "--out");  // before the inference: an unwritable --out fails at once
  const ModelAndData m = load_and_infer(a);
  const double frame_rate = data_frame_rate(m);
  constexpr size_t kBins = std::size(kGapLengthBins);
  // Per method, in the order of the first sequence: the error overall, then per gap-length bin.
  std::vector<std::pair<std::string, std::array<ErrorSums, kBins + 1>>> errors;
  CalibrationSums calibration;  // of imputed_sd on the hidden entries
  std::array<CalibrationSums, kBins> bin_calibration;
  long filled_total = 0;
  for (size_t n = 0; n < m.posteriors.size(); ++n) {
    const Sequence& s = m.data.sequences[n];
    const Imputation imputation = imputer == Imputer::kCombined
                                      ? impute_combined(m.model, s, m.posteriors[n], infer_options_from(a))
                                      : impute_from(m.model, s.values, m.posteriors[n], imputer);
    const RowMatrix& mean = imputation.recon_mean;
    const RowMatrix& imputed = imputation.mean;
    const RowMatrix& imputed_sd = imputation.sd;
    filled_total += s.values.array().isNaN().count();
    const std::string folder = sequence_folder(staged.path(), s.name);
    write_csv(folder + "/imputed.csv", s.columns, imputed);
    write_csv(folder + "/imputed_sd.csv", s.columns, imputed_sd);
    if (m.data.hidden.empty()) continue;
    const HiddenMask& mask = m.data.hidden[n];
    const RowMatrix truth = mask.select(m.data.originals[n].values, RowMatrix::Constant(mask.rows(), mask.cols(), std::nan("")));
    // "model" is the imputer that wrote imputed.csv; then every imputer and the baselines.
    std::vector<std::pair<std::string, RowMatrix>> fills{{"model", imputed}};
    for (Imputer other : kImputers) {
      std::string name = to_string(other);  // residual-spline -> residual_spline
      std::replace(name.begin(), name.end(), '-', '_');
      fills.push_back({name, other == imputer               ? imputed
                             : other == Imputer::kCombined ? impute_combined(m.model, s, m.posteriors[n], infer_options_from(a)).mean
                                                           : impute_missing(s.values, mean, other)});
    }
    const int width = has_xyz_triplets(s.columns) ? 3 : 1;
    fills.push_back({"linear_interpolation", fill_linear(s.values)});
    fills.push_back({"cubic_spline", fill_cubic_spline(s.values)});
    fills.push_back({"pca_regression", fill_cubic_spline(fill_pca_regression(s.values, width))});
    if (width == 3) fills.push_back({"rigid_body", fill_cubic_spline(fill_rigid_body(s.values))});
    std::vector<RowMatrix> bin_truth;
    for (const GapLengthBin& bin : kGapLengthBins) {
      bin_truth.push_back(frame_rate > 0 ? truth_in_gap_bin(truth, s.values, frame_rate, bin) : RowMatrix());
    }
    for (const auto& [name, fill] : fills) {
      auto found = std::find_if(errors.begin(), errors.end(), [&, &name = name](const auto& e) { return e.first == name; });
      if (found == errors.end()) found = errors.insert(errors.end(), {name, {}});
      found->second[0] += error_sums(truth, fill);
      for (size_t b = 0; b < kBins && frame_rate > 0; ++b) found->second[b + 1] += error_sums(bin_truth[b], fill);
    }
    calibration += calibration_sums(truth, imputed, imputed_sd, 0);
    for (size_t b = 0; b < kBins && frame_rate > 0; ++b) bin_calibration[b] += calibration_sums(bin_truth[b], imputed, imputed_sd, 0);
    write_hidden_entries(folder + "/hidden.csv", m.data.originals[n], mask);
  }
  if (!a.has("--quiet")) std::printf("filled %ld missing entries in %zu sequences (%s): %s/NAME/imputed.csv\n", filled_total,
              m.data.sequences.size(), imputer_name.c_str(), out.c_str());
  if (!m.data.hidden.empty()) {
    const ErrorSums& chosen = errors.front().second[0];
    if (!a.has("--quiet")) {
      std::printf("hidden entries (%ld), RMSE in the data's units (NRMSE %%); imputed_sd: %.1f%% of them within +-1.96 sd, "
                  "rms standardised error %.2f\n",
                  chosen.count, 100.0 * calibration.coverage_95(), calibration.z_rms());
      std::printf("  %-24s %12s %8s", "", "all", "");
      for (const GapLengthBin& bin : kGapLengthBins) std::printf(" %12s", frame_rate > 0 ? bin.label().c_str() : "");
      std::printf("\n");
      for (size_t e = 1; e < errors.size(); ++e) {
        const auto& [name, error] = errors[e];
        std::printf("  %-24s %12.6g  (%.4g%%)", name.c_str(), error[0].rmse(), error[0].nrmse_percent());
        for (size_t b = 0; b < kBins && frame_rate > 0; ++b) std::printf(" %12.6g", error[b + 1].rmse());
        std::printf("%s\n", name == imputer_name || (name == "residual_spline" && imputer == Imputer::kResidualSpline) ||
                                     (name == "residual_interpolation" && imputer == Imputer::kResidualInterpolation) ||
                                     (name == "posterior_mean" && imputer == Imputer::kPosteriorMean)
                                 ? "  <- imputed.csv" : "");
      }
      if (frame_rate <= 0) std::printf("  (no frame rate: no gap-length bins)\n");
    }
    Json json = {{"hidden_entries", chosen.count}, {"imputer", imputer_name}};
    Json rmse, nrmse;
    for (const auto& [name, error] : errors) {
      rmse[name] = error[0].rmse();
      nrmse[name] = error[0].nrmse_percent();
    }
    json["rmse"] = rmse;
    json["nrmse"] = nrmse;
    json["sd_coverage_95"] = calibration.coverage_95();
    json["sd_z_rms"] = calibration.z_rms();
    if (frame_rate > 0) {
      // Per gap length (the run of missing frames that holds each hidden entry): RMSE of every
      // method, the entries scored and the sd's coverage; null where a bin holds none.
      Json by_length;
      for (size_t b = 0; b < kBins; ++b) {
        Json bin_rmse;
        for (const auto& [name, error] : errors) bin_rmse[name] = error[b + 1].count ? error[b + 1].rmse() : NAN;
        by_length[kGapLengthBins[b].label()] = {
            {"hidden_entries", errors.front().second[b + 1].count},
            {"sd_coverage_95", bin_calibration[b].count ? bin_calibration[b].coverage_95() : NAN},
            {"rmse", bin_rmse}};
      }
      json["by_gap_length"] = by_length;
    }
    write_file_atomically((fs::path(staged.path()) / "metrics.json").string(), json_text(json));
  }
  staged.commit();
  return 0;
}

}  // namespace switchdyn
