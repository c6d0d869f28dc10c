// switchdyn select: fits every setting of a grid of states, latent dimensions and lags on the
// training part of each split, scores it on the held-out part, and recommends one setting.

#include <cstdio>
#include <fstream>
#include <thread>

#include "datasets/errors.h"
#include "datasets/output_folder.h"
#include "plots/selection_figure.h"
#include "solvers/train/model_selection.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/fit_arguments.h"
#include "tools/selection_commands.h"

namespace switchdyn {
namespace {

// The criteria whose paired 1-SE rule recommends setting g.
std::vector<std::string> criteria_recommending(const SelectionResult& result, int g) {
  std::vector<std::string> names;
  for (int i = 0; i < kNumCriteria; ++i) {
    if (result.choice[i].chosen == g) names.push_back(to_string(static_cast<Criterion>(i)));
  }
  return names;
}

// "1..8", "2,5,10" or a mix ("1..3,6"), each value in [min, max], none twice.
std::vector<int> parse_integer_list(const std::string& option, const std::string& text, int min, int max) {
  std::vector<int> values;
  auto fail = [&]() {
    return UsageError(option + ": expected integers in " + std::to_string(min) + ".." + std::to_string(max) +
                      " such as 1..4 or 2,5,10, got '" + text + "'");
  };
  auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || s.size() > 6) throw fail();
    const int v = std::stoi(s);
    if (v < min || v > max) throw fail();
    return v;
  };
  size_t begin = 0;
  while (begin <= text.size()) {
    const size_t comma = text.find(',', begin);
    const std::string item = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    const size_t dots = item.find("..");
    if (dots == std::string::npos) {
      values.push_back(number(item));
    } else {
      const int lo = number(item.substr(0, dots)), hi = number(item.substr(dots + 2));
      if (hi < lo) throw fail();
      for (int v = lo; v <= hi; ++v) values.push_back(v);
    }
    if (comma == std::string::npos) break;
    begin = comma + 1;
  }
  std::vector<int> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
    throw UsageError(option + ": a value is listed twice in '" + text + "'");
  }
  return values;
}

std::string number(double v, const char* format = "%.4f") {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

void write_tables(const SelectionResult& result, const std::string& dir) {
  std::ofstream summary(dir + "/selection.csv");
  summary << "states,latent,lags,parameters,fits";
  for (int i = 0; i < kNumCriteria; ++i) {
    const std::string name = to_string(static_cast<Criterion>(i));
    summary << "," << name << "_mean," << name << "_se";
  }
  summary << ",recommended_by\n";
  for (size_t g = 0; g < result.settings.size(); ++g) {
    const SettingSummary& s = result.settings[g];
    summary << s.config.num_states << "," << s.config.latent_dim << ",\"" << format_lags(s.config.lags) << "\","
            << s.parameters << "," << s.replicates;
    for (int i = 0; i < kNumCriteria; ++i) summary << "," << number(s.mean[i], "%.6g") << "," << number(s.se[i], "%.6g");
    std::string by;
    for (const std::string& name : criteria_recommending(result, static_cast<int>(g))) by += (by.empty() ? "" : " ") + name;
    summary << "," << by << "\n";
  }
  std::ofstream fits(dir + "/fits.csv");
  fits << "states,latent,lags,split,seed";
  for (int i = 0; i < kNumCriteria; ++i) fits << "," << to_string(static_cast<Criterion>(i));
  fits << ",train_elbo,seconds\n";
  for (const ReplicateScore& r : result.replicates) {
    const ModelConfig& c = result.settings[r.setting].config;
    fits << c.num_states << "," << c.latent_dim << ",\"" << format_lags(c.lags) << "\",\"" << result.split_names[r.split]
         << "\"," << r.seed;
    for (int i = 0; i < kNumCriteria; ++i) fits << "," << number(r.score[i], "%.6g");
    fits << "," << number(r.train_elbo, "%.6g") << "," << number(r.seconds, "%.3f") << "\n";
  }
  if (!summary || !fits) throw std::runtime_error(dir + ": cannot write the selection tables");
}

SelectionFigure selection_figure(const SelectionResult& result, Criterion deciding, const std::string& title) {
  // One curve per (K, lags), points along S, in the grid's order.
  std::vector<std::pair<int, std::vector<int>>> keys;
  for (const SettingSummary& s : result.settings) {
    const std::pair<int, std::vector<int>> key{s.config.latent_dim, s.config.lags};
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  bool several_lags = false;
  for (const auto& k : keys) several_lags = several_lags || k.second != keys.front().second;
  SelectionFigure figure;
  figure.title = title;
  for (int i = 0; i < kNumCriteria; ++i) {
    const Criterion criterion = static_cast<Criterion>(i);
    SelectionPanel panel;
    // The predictive score's full name does not fit a panel's width.
    const std::string name = criterion == Criterion::kHeldoutPredictive ? "held-out pred. log-lik./frame" : describe(criterion);
    panel.title = name + (higher_is_better(criterion) ? " (higher is better)" : " (lower is better)");
    panel.deciding = criterion == deciding;
    for (size_t k = 0; k < keys.size(); ++k) {
      SelectionCurve curve;
      std::vector<bool> within;
      curve.label = "K=" + std::to_string(keys[k].first) + (several_lags ? " lags {" + format_lags(keys[k].second) + "}" : "");
      for (size_t g = 0; g < result.settings.size(); ++g) {
        const SettingSummary& s = result.settings[g];
        if (s.config.latent_dim != keys[k].first || s.config.lags != keys[k].second) continue;
        const int point = static_cast<int>(curve.states.size());
        if (static_cast<int>(g) == result.choice[static_cast<int>(deciding)].chosen) {
          panel.chosen_curve = static_cast<int>(k);
          panel.chosen_point = point;
        }
        if (static_cast<int>(g) == result.choice[i].best) {
          panel.best_curve = static_cast<int>(k);
          panel.best_point = point;
        }
        within.push_back(result.choice[i].within[g]);
        curve.states.push_back(s.config.num_states);
        curve.mean.push_back(s.mean[i]);
        curve.se.push_back(s.se[i]);
      }
      panel.curves.push_back(curve);
      panel.within.push_back(within);
    }
    figure.panels.push_back(panel);
  }
  figure.caption = "Recommended by the " + describe(deciding) + ": " + result.explanation(deciding) +
                   ". Bars: +/- 1 SE of the mean over " + std::to_string(result.split_names.size()) + " split(s) x seeds; x: best of each score.";
  return figure;
}

}  // namespace

int run_select(const std::vector<std::string>& args) {
  std::set<std::string> options = fit_tuning_options();
  options.insert({"--states", "--latent", "--lags", "--folds", "--holdout", "--seeds", "--seed", "--restarts",
                  "--threads", "--criterion", "--out", "--title"});
  std::set<std::string> flags = fit_tuning_flags();
  flags.insert("--quiet");
  const Arguments a(args, with_data_options(options), with_data_flags(flags));
  const std::string out = a.text("--out");
  const std::vector<int> states = parse_integer_list("--states", a.text_or("--states", "1..4"), 1, 64);
  const std::vector<int> latent = parse_integer_list("--latent", a.text_or("--latent", "2"), 1, 256);
  std::vector<std::vector<int>> lags;
  for (const std::string& text : a.has("--lags") ? a.list("--lags") : std::vector<std::string>{"1,2"}) {
    lags.push_back(parse_lags(text));
  }
  if (a.has("--folds") && a.has("--holdout")) throw UsageError("give --folds N or --holdout F, not both");
  const Criterion criterion = parse_criterion(a.text_or("--criterion", "predictive"));
  ModelConfig base;
  if (a.has("--transition")) base.transition = parse_transition_type(a.text("--transition"));
  base.switching = switching_from(a);
  const std::vector<ModelConfig> grid = selection_grid(base, states, latent, lags);

  SelectionOptions selection;
  selection.fit = fit_options_from(a);
  selection.fit.num_threads = 1;  // the grid's fits run side by side instead
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  selection.jobs = static_cast<int>(a.integer_or("--threads", cores, 1, 256));
  selection.seeds = static_cast<int>(a.integer_or("--seeds", selection.seeds, 1, 1000));
  selection.restarts = restart_options_from(a);
  const double holdout = a.number_or("--holdout", 0.25, 0.01, 0.99);
  const int folds = static_cast<int>(a.integer_or("--folds", 5, 2, 1000));

  const LoadedData data = load_data(a);
  int max_lag = 0;
  for (const ModelConfig& c : grid) max_lag = std::max(max_lag, c.max_lag());
  const int min_frames = 2 * max_lag + 2;
  const std::vector<DataSplit> splits = a.has("--holdout")
                                            ? std::vector<DataSplit>{holdout_split(data.sequences, holdout, min_frames)}
                                            : fold_splits(data.sequences, folds, min_frames);
  StagedFolder staged(out, "--out");
  const bool quiet = a.has("--quiet");
  const int total = static_cast<int>(grid.size() * splits.size()) * selection.seeds;
  std::fprintf(stderr, "select: %zu settings x %zu split(s) x %d seed(s) = %d fits, %d at a time\n", grid.size(),
               splits.size(), selection.seeds, total, std::min(selection.jobs, total));
  if (!quiet) {
    selection.on_fit = [](int done, int all) {
      std::fprintf(stderr, "\rselect: %d/%d fits", done, all);
      if (done == all) std::fputc('\n', stderr);
    };
  }
  const SelectionResult result = run_selection(splits, grid, selection);
  if (result.choice[static_cast<int>(criterion)].chosen < 0) throw std::runtime_error("no setting could be scored (every fit failed)");
  write_tables(result, staged.path());
  const std::string title = a.text_or("--title", "Model selection");
  draw_selection(selection_figure(result, criterion, title), staged.path() + "/selection.png");
  {
    std::ofstream why(staged.path() + "/recommendation.txt");
    why << "recommended: " << describe_setting(result.settings[result.choice[static_cast<int>(criterion)].chosen].config)
        << "\nwhy: " << result.explanation(criterion) << "\n";
    for (int i = 0; i < kNumCriteria; ++i) {
      why << to_string(static_cast<Criterion>(i)) << ": " << result.explanation(static_cast<Criterion>(i)) << "\n";
    }
  }
  staged.commit();

  std::printf("%-26s %6s %5s  %-20s %-20s %-20s %-20s\n", "setting", "params", "fits", "held-out pred. LL/fr",
              "held-out ELBO/frame", "held-out NRMSE%", "BIC/frame");
  for (size_t g = 0; g < result.settings.size(); ++g) {
    const SettingSummary& s = result.settings[g];
    std::string marks;
    for (const std::string& name : criteria_recommending(result, static_cast<int>(g))) marks += " <" + name;
    auto cell = [&](int i) { return number(s.mean[i], "%.4f") + " +/- " + number(s.se[i], "%.3f"); };
    std::printf("%-26s %6ld %5d  %-20s %-20s %-20s %-20s%s\n", describe_setting(s.config).c_str(), s.parameters,
                s.replicates, cell(0).c_str(), cell(1).c_str(), cell(2).c_str(), cell(3).c_str(), marks.c_str());
  }
  const PairedChoice& chosen = result.choice[static_cast<int>(criterion)];
  std::printf("recommended: %s\nwhy: %s\n", describe_setting(result.settings[chosen.chosen].config).c_str(),
              result.explanation(criterion).c_str());
  std::printf("outputs written to %s (selection.csv, fits.csv, selection.png, recommendation.txt)\n", out.c_str());
  return 0;
}

}  // namespace switchdyn
