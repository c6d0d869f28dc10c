// switchdyn plot KIND ...: the paper's figures for the user's own data, as PNG or SVG.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "datasets/csv.h"
#include "datasets/errors.h"
#include "plots/figures.h"
#include "plots/flow_field.h"
#include "plots/labels.h"
#include "plots/motion_inputs.h"
#include "solvers/model/model_io.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/viz_commands.h"

namespace switchdyn {

const char* const kPlotUsage = R"(  switchdyn plot segmentation --states P [P...] --out FILE.png|svg [--labels FILE...] [--model M | --fps F]
                  [--title T] [--width PX]     coloured state strips, one per sequence (P: states.csv or an infer folder)
  switchdyn plot prediction --infer DIR[/NAME] --data PATH [data options] --out FILE [--model M]
                  [--channels A,B] [--band K] [--sequence NAME]   one-step prediction vs truth, +- K sd shaded
  switchdyn plot elbo --history FILE.csv --out FILE [--title T]   ELBO and its three terms per round
  switchdyn plot flow --model M --infer DIR[/NAME] --out FILE [--grid N] [--steps N] [--rollouts N]
                  state-specific flow field and roll-outs (2-D data or K = 2)
  switchdyn plot generated --generated FILE... --out FILE [--channels A,B] [--plane | --time] [--file-states 0,1,..]
                  per-file (e.g. per-state) trajectories of `generate` output
  switchdyn plot all --model M --infer DIR --data PATH... [data options] --out DIR [--history FILE.csv]
                  [--generated FILE...] [--labels FILE...] [--format png|svg]   every figure that applies,
                  and DIR/viewer_NAME.html (switchdyn view) for each sequence
)";

namespace {

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::set<std::string> merged(std::set<std::string> own, const std::set<std::string>& more) {
  own.insert(more.begin(), more.end());
  return own;
}

// The states.csv files named by P...: a file, an infer folder DIR/NAME, or DIR.
std::vector<std::string> states_files(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    if (std::filesystem::is_regular_file(p)) {
      files.push_back(p);
      continue;
    }
    for (const std::string& folder : infer_folders(p)) files.push_back(folder + "/states.csv");
  }
  return files;
}

// Frame rate of the states/predictions: --fps, else the model's (what infer resampled to).
double states_frame_rate(const Arguments& a, const Model* model) {
  if (a.has("--fps")) return a.number_or("--fps", 0, 1e-6, 1e6);
  return model ? model->frame_rate : 0.0;
}

void write_segmentation(const std::vector<std::string>& state_paths, const std::vector<std::string>& label_paths,
                        double frame_rate, const std::string& title, int width, const std::string& out) {
  const std::vector<std::string> files = states_files(state_paths);
  if (!label_paths.empty() && label_paths.size() != files.size()) {
    throw UsageError("--labels: give one label file per sequence (" + std::to_string(files.size()) + " sequences, " +
                     std::to_string(label_paths.size()) + " label files)");
  }
  SegmentationFigure figure;
  figure.frame_rate = frame_rate;
  figure.title = title;
  figure.width = width;
  for (size_t i = 0; i < files.size(); ++i) {
    const StatePath path = read_states_csv(files[i]);
    SegmentationStrip strip{path.name, path.states, {}};
    if (!label_paths.empty()) strip.labels = read_frame_labels(label_paths[i], static_cast<int>(path.states.size()), frame_rate);
    figure.num_states = std::max(figure.num_states, static_cast<int>(path.probabilities.cols()));
    figure.strips.push_back(std::move(strip));
  }
  draw_segmentation(figure, out);
  std::printf("wrote %s (%zu sequences)\n", out.c_str(), files.size());
}

// Up to `count` channels that move the most: largest variance about a straight-line trend (so a
// walk's steady travel does not outrank its swinging limbs).
std::vector<std::string> liveliest_channels(const Sequence& s, size_t count) {
  std::vector<std::pair<double, int>> spread;
  for (int c = 0; c < s.num_channels(); ++c) {
    // Least-squares line through the observed values, then the variance of what is left.
    double n = 0, st = 0, sv = 0, stt = 0, stv = 0;
    for (long t = 0; t < s.num_frames(); ++t) {
      const double v = s.values(t, c);
      if (!std::isfinite(v)) continue;
      n += 1; st += t; sv += v; stt += double(t) * t; stv += t * v;
    }
    double residual = 0;
    if (n > 1) {
      const double slope = (n * stt - st * st) > 0 ? (n * stv - st * sv) / (n * stt - st * st) : 0.0;
      const double intercept = (sv - slope * st) / n;
      for (long t = 0; t < s.num_frames(); ++t) {
        const double v = s.values(t, c);
        if (std::isfinite(v)) residual += (v - intercept - slope * t) * (v - intercept - slope * t);
      }
      residual /= n;
    }
    spread.emplace_back(residual, c);
  }
  std::stable_sort(spread.begin(), spread.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<int> picked;
  for (size_t i = 0; i < spread.size() && i < count; ++i) picked.push_back(spread[i].second);
  std::sort(picked.begin(), picked.end());
  std::vector<std::string> names;
  for (int c : picked) names.push_back(s.columns[c]);
  return names;
}

void write_prediction(const std::string& folder, const Sequence& truth, const Model* model,
                      const std::vector<std::string>& wanted, double band, double frame_rate, const std::string& out) {
  const Sequence mean = read_csv_sequence(folder + "/prediction.csv");
  const Sequence sd = read_csv_sequence(folder + "/prediction_sd.csv");
  const StatePath states = read_states_csv(folder + "/states.csv");
  if (mean.num_frames() != truth.num_frames()) {
    throw InputError(folder + "/prediction.csv: has " + std::to_string(mean.num_frames()) + " frames but the data " +
                     truth.name + " has " + std::to_string(truth.num_frames()) +
                     " after preprocessing: load it as infer did (give --model, or infer's --fps and data options)");
  }
  const std::vector<std::string> names = wanted.empty() ? liveliest_channels(truth, 3) : wanted;
  const std::vector<int> ti = column_indices(truth.columns, names, truth.source.empty() ? truth.name : truth.source);
  const std::vector<int> mi = column_indices(mean.columns, names, folder + "/prediction.csv");
  const std::vector<int> si = column_indices(sd.columns, names, folder + "/prediction_sd.csv");
  PredictionFigure figure;
  figure.title = "One-step prediction: " + truth.name;
  figure.band_sds = band;
  figure.frame_rate = frame_rate;
  figure.states = states.states;
  figure.num_states = static_cast<int>(states.probabilities.cols());
  figure.first_predicted = model ? model->config().max_lag() : 0;
  for (size_t i = 0; i < names.size(); ++i) {
    figure.channels.push_back({names[i], truth.values.col(ti[i]), mean.values.col(mi[i]), sd.values.col(si[i])});
  }
  draw_prediction(figure, out);
  std::printf("wrote %s (%s: %zu channels)\n", out.c_str(), truth.name.c_str(), names.size());
}

void write_flow(const Model& model, const std::string& folder, const FlowFieldOptions& options, const std::string& out) {
  const Sequence latents = read_csv_sequence(folder + "/latents.csv");
  const int k = model.config().latent_dim;
  std::vector<std::string> names;
  for (int i = 0; i < k; ++i) names.push_back("z" + std::to_string(i) + "_mean");
  const std::vector<int> cols = column_indices(latents.columns, names, folder + "/latents.csv");
  RowMatrix means(latents.num_frames(), k);
  for (int i = 0; i < k; ++i) means.col(i) = latents.values.col(cols[i]);
  const FlowField field = compute_flow_field(model, means, options);
  FlowFigure figure;
  figure.title = std::string("State-specific flow (") + (field.data_space ? "data space" : "latent space") + ")";
  figure.x_label = field.axis_names[0];
  figure.y_label = field.axis_names[1];
  figure.data_path = field.data_path;
  figure.data_states = read_states_csv(folder + "/states.csv").states;
  for (const StateFlow& s : field.states) figure.states.push_back({s.from, s.to, s.rollouts});
  draw_flow_field(figure, out);
  std::printf("wrote %s (%zu states)\n", out.c_str(), field.states.size());
}

void write_generated(const std::vector<std::string>& files, const std::vector<std::string>& wanted, int plane_mode,
                     const std::vector<int>& file_states, const std::string& out) {
  if (!file_states.empty() && file_states.size() != files.size()) {
    throw UsageError("--file-states: give one state per --generated file");
  }
  std::vector<GeneratedMotion> motions;
  for (const std::string& f : files) motions.push_back(read_generated_csv(f));
  TrajectoryFigure figure;
  std::vector<std::string> names = wanted;
  if (names.empty()) {
    if (motions[0].channels.size() == 2) {
      names = motions[0].channels;
    } else {
      Sequence first;
      first.columns = motions[0].channels;
      first.values = motions[0].samples[0];
      names = liveliest_channels(first, 3);
    }
  }
  figure.channels = names;
  figure.plane = plane_mode > 0 || (plane_mode == 0 && names.size() == 2);
  if (figure.plane && names.size() != 2) throw UsageError("--plane needs exactly two channels (--channels A,B)");
  for (size_t f = 0; f < motions.size(); ++f) {
    const std::vector<int> cols = column_indices(motions[f].channels, names, files[f]);
    TrajectoryPanel panel;
    panel.title = motions[f].name + (motions[f].samples.size() > 1 ? " (" + std::to_string(motions[f].samples.size()) + " samples)" : "");
    panel.colour_state = file_states.empty() ? -1 : file_states[f];
    for (size_t k = 0; k < motions[f].samples.size(); ++k) {
      TrajectoryPath path;
      path.points.resize(motions[f].samples[k].rows(), static_cast<long>(cols.size()));
      for (size_t c = 0; c < cols.size(); ++c) path.points.col(static_cast<long>(c)) = motions[f].samples[k].col(cols[c]);
      if (!motions[f].states.empty()) path.states = motions[f].states[k];
      panel.paths.push_back(std::move(path));
    }
    figure.panels.push_back(std::move(panel));
  }
  draw_trajectories(figure, out);
  std::printf("wrote %s (%zu files)\n", out.c_str(), files.size());
}

FlowFieldOptions flow_options_from(const Arguments& a) {
  FlowFieldOptions o;
  o.grid = static_cast<int>(a.integer_or("--grid", o.grid, 2, 100));
  o.rollout_steps = static_cast<int>(a.integer_or("--steps", o.rollout_steps, 1, 100000));
  o.num_rollouts = static_cast<int>(a.integer_or("--rollouts", o.num_rollouts, 0, 100));
  return o;
}

std::vector<int> integer_list(const Arguments& a, const std::string& name) {
  std::vector<int> out;
  if (!a.has(name)) return out;
  for (const std::string& item : split_commas(a.text(name))) {
    char* end = nullptr;
    const long v = std::strtol(item.c_str(), &end, 10);
    if (*end != '\0' || v < 0 || v > 1000) throw UsageError(name + ": expected state numbers such as 0,1; found '" + item + "'");
    out.push_back(static_cast<int>(v));
  }
  return out;
}

// The data sequence of an infer folder (named by the folder), from --data.
const Sequence& sequence_named(const std::vector<Sequence>& sequences, const std::string& name) {
  for (const Sequence& s : sequences) if (s.name == name) return s;
  std::string known;
  for (const Sequence& s : sequences) known += (known.empty() ? "" : ", ") + s.name;
  throw InputError("--data holds no sequence named '" + name + "' (the infer folder's name); it holds: " + known);
}

int plot_all(const Arguments& a) {
  const Model model = load_model(a.text("--model"));
  const std::string out = a.text("--out"), ext = "." + a.text_or("--format", "png");
  if (ext != ".png" && ext != ".svg") throw UsageError("--format: expected png or svg, found '" + ext.substr(1) + "'");
  const std::vector<std::string> folders = infer_folders(a.text("--infer"));
  const double rate = states_frame_rate(a, &model);
  std::filesystem::create_directories(out);  // after the inputs are checked: no empty folder on error
  write_segmentation({a.text("--infer")}, a.list("--labels"), rate, "Segmentation", 1000, out + "/segmentation" + ext);
  const LoadedData data = load_data(a, model.frame_rate);
  for (const std::string& folder : folders) {
    const std::string name = std::filesystem::path(folder).filename().string();
    write_prediction(folder, sequence_named(data.originals, name), &model, {}, 1.0, rate, out + "/prediction_" + name + ext);
  }
  if (a.has("--history")) draw_fit_history(read_fit_history(a.text("--history")), "Fit: ELBO per round", out + "/elbo" + ext);
  if (a.has("--history")) std::printf("wrote %s\n", (out + "/elbo" + ext).c_str());
  if (model.params.num_channels == 2 || model.config().latent_dim == 2) {
    write_flow(model, folders[0], FlowFieldOptions{}, out + "/flow" + ext);
  } else {
    std::printf("no flow field: it needs 2-D data or K = 2 (this model: %d channels, K = %d)\n", model.params.num_channels,
                model.config().latent_dim);
  }
  if (a.has("--generated")) write_generated(a.list("--generated"), {}, 0, {}, out + "/generated" + ext);
  // And the viewer page of each sequence, with the same data options.
  for (const std::string& folder : folders) {
    const std::string name = std::filesystem::path(folder).filename().string();
    std::vector<std::string> view_args = {"--model", a.text("--model"), "--infer", folder, "--out", out + "/viewer_" + name + ".html"};
    for (const std::string& option : data_valued_options()) {
      if (!a.has(option)) continue;
      view_args.push_back(option);
      for (const std::string& v : a.list(option)) view_args.push_back(v);
    }
    for (const std::string& flag : data_flag_options()) if (a.has(flag)) view_args.push_back(flag);
    if (a.has("--generated")) {
      view_args.push_back("--generated");
      for (const std::string& g : a.list("--generated")) view_args.push_back(g);
    }
    run_view(view_args);
  }
  return 0;
}

}  // namespace

int run_plot(const std::vector<std::string>& args) {
  if (args.empty() || args[0].rfind("--", 0) == 0) {
    throw UsageError("plot needs a kind first: segmentation, prediction, elbo, flow, generated or all");
  }
  const std::string kind = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (kind == "segmentation") {
    const Arguments a(rest, {"--states", "--labels", "--model", "--fps", "--title", "--width", "--out"}, {});
    if (!a.has("--states")) throw UsageError("--states: required (states.csv files or infer output folders)");
    std::unique_ptr<Model> model;
    if (a.has("--model")) model = std::make_unique<Model>(load_model(a.text("--model")));
    write_segmentation(a.list("--states"), a.list("--labels"), states_frame_rate(a, model.get()), a.text_or("--title", "Segmentation"),
                       static_cast<int>(a.integer_or("--width", 1000, 300, 8000)), a.text("--out"));
    return 0;
  }
  if (kind == "prediction") {
    const Arguments a(rest, merged({"--infer", "--model", "--channels", "--band", "--sequence", "--out"}, data_valued_options()),
                      data_flag_options());
    require_image_path(a.text("--out"));
    std::unique_ptr<Model> model;
    if (a.has("--model")) model = std::make_unique<Model>(load_model(a.text("--model")));
    const std::vector<std::string> folders = infer_folders(a.text("--infer"));
    std::string folder = folders[0];
    if (a.has("--sequence")) {
      const auto it = std::find_if(folders.begin(), folders.end(), [&](const std::string& f) {
        return std::filesystem::path(f).filename() == a.text("--sequence");
      });
      if (it == folders.end()) throw InputError(a.text("--infer") + ": holds no sequence '" + a.text("--sequence") + "'");
      folder = *it;
    } else if (folders.size() > 1) {
      throw UsageError("--infer holds " + std::to_string(folders.size()) + " sequences: name one with --sequence NAME");
    }
    const LoadedData data = load_data(a, model ? model->frame_rate : 0.0);
    const Sequence& truth = sequence_named(data.originals, std::filesystem::path(folder).filename().string());
    const double rate = a.has("--fps") || model ? states_frame_rate(a, model.get()) : truth.frame_rate;
    write_prediction(folder, truth, model.get(), a.has("--channels") ? split_commas(a.text("--channels")) : std::vector<std::string>{},
                     a.number_or("--band", 1.0, 0.0, 10.0), rate, a.text("--out"));
    return 0;
  }
  if (kind == "elbo") {
    const Arguments a(rest, {"--history", "--out", "--title"}, {});
    require_image_path(a.text("--out"));
    draw_fit_history(read_fit_history(a.text("--history")), a.text_or("--title", "Fit: ELBO per round"), a.text("--out"));
    std::printf("wrote %s\n", a.text("--out").c_str());
    return 0;
  }
  if (kind == "flow") {
    const Arguments a(rest, {"--model", "--infer", "--out", "--grid", "--steps", "--rollouts", "--sequence"}, {});
    require_image_path(a.text("--out"));
    const Model model = load_model(a.text("--model"));
    std::vector<std::string> folders = infer_folders(a.text("--infer"));
    std::string folder = folders[0];
    if (a.has("--sequence")) folder = a.text("--infer") + "/" + a.text("--sequence");
    write_flow(model, folder, flow_options_from(a), a.text("--out"));
    return 0;
  }
  if (kind == "generated") {
    const Arguments a(rest, {"--generated", "--out", "--channels", "--file-states", "--title"}, {"--plane", "--time"});
    require_image_path(a.text("--out"));
    if (a.has("--plane") && a.has("--time")) throw UsageError("--plane and --time exclude each other");
    write_generated(a.list("--generated"), a.has("--channels") ? split_commas(a.text("--channels")) : std::vector<std::string>{},
                    a.has("--plane") ? 1 : a.has("--time") ? -1 : 0, integer_list(a, "--file-states"), a.text("--out"));
    return 0;
  }
  if (kind == "all") {
    const Arguments a(rest, merged({"--model", "--infer", "--out", "--history", "--generated", "--labels", "--format"}, data_valued_options()),
                      data_flag_options());
    return plot_all(a);
  }
  throw UsageError("unknown plot kind '" + kind + "' (kinds: segmentation, prediction, elbo, flow, generated, all)");
}

}  // namespace switchdyn
