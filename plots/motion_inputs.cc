#include "plots/motion_inputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "datasets/csv.h"
#include "datasets/errors.h"

namespace switchdyn {
namespace fs = std::filesystem;

StatePath read_states_csv(const std::string& path) {
  const Sequence table = read_csv_sequence(path);
  const auto state = std::find(table.columns.begin(), table.columns.end(), "state");
  if (state == table.columns.end()) {
    throw InputError(path + ": expected a 'state' column (the states.csv `switchdyn infer` writes)");
  }
  StatePath p;
  const fs::path file(path);
  p.name = file.filename() == "states.csv" && file.has_parent_path() ? fs::absolute(file).parent_path().filename().string()
                                                                      : file.stem().string();
  const long col = state - table.columns.begin();
  std::vector<long> prob_cols;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].rfind("p_state", 0) == 0) prob_cols.push_back(static_cast<long>(c));
  }
  p.probabilities.resize(table.num_frames(), static_cast<long>(prob_cols.size()));
  for (long t = 0; t < table.num_frames(); ++t) {
    const double v = table.values(t, col);
    if (!std::isfinite(v) || v < 0 || v != std::floor(v) || v > 1e6) {
      throw InputError(located(path, t + 2, "column 'state': expected a state number (0, 1, ...), found " + std::to_string(v)));
    }
    p.states.push_back(static_cast<int>(v));
    for (size_t k = 0; k < prob_cols.size(); ++k) p.probabilities(t, static_cast<long>(k)) = table.values(t, prob_cols[k]);
  }
  return p;
}

std::vector<std::string> infer_folders(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
  if (!fs::is_directory(path, ec)) throw InputError(path + ": expected an `infer` output folder (DIR or DIR/NAME)");
  if (fs::exists(fs::path(path) / "states.csv", ec)) return {path};
  std::vector<std::string> found;
  for (const auto& entry : fs::directory_iterator(path)) {
    if (entry.is_directory() && fs::exists(entry.path() / "states.csv", ec)) found.push_back(entry.path().string());
  }
  if (found.empty()) throw InputError(path + ": holds no states.csv, nor folders that do (expected `infer --out` output)");
  std::sort(found.begin(), found.end());
  return found;
}

GeneratedMotion read_generated_csv(const std::string& path) {
  const Sequence table = read_csv_sequence(path);
  GeneratedMotion g;
  g.name = table.name;
  long sample_col = -1, state_col = -1;
  std::vector<long> data_cols;
  for (size_t c = 0; c < table.columns.size(); ++c) {
    const std::string& name = table.columns[c];
    if (name == "sample") sample_col = static_cast<long>(c);
    else if (name == "state") state_col = static_cast<long>(c);
    else if (name != "step" && name != "frame") {
      data_cols.push_back(static_cast<long>(c));
      g.channels.push_back(name);
    }
  }
  if (g.channels.empty()) throw InputError(path + ": holds no data columns");
  std::map<long, std::vector<long>> rows_of;  // sample id -> rows, in file order
  for (long t = 0; t < table.num_frames(); ++t) {
    double id = sample_col >= 0 ? table.values(t, sample_col) : 0.0;
    if (!std::isfinite(id)) throw InputError(located(path, t + 2, "column 'sample': expected a sample number"));
    rows_of[std::lround(id)].push_back(t);
  }
  for (const auto& [id, rows] : rows_of) {
    RowMatrix m(static_cast<long>(rows.size()), static_cast<long>(data_cols.size()));
    std::vector<int> states;
    for (size_t i = 0; i < rows.size(); ++i) {
      for (size_t c = 0; c < data_cols.size(); ++c) m(static_cast<long>(i), static_cast<long>(c)) = table.values(rows[i], data_cols[c]);
      if (state_col >= 0) {
        const double s = table.values(rows[i], state_col);
        if (!std::isfinite(s) || s < 0 || s != std::floor(s)) {
          throw InputError(located(path, rows[i] + 2, "column 'state': expected a state number (0, 1, ...)"));
        }
        states.push_back(static_cast<int>(s));
      }
    }
    g.samples.push_back(std::move(m));
    g.states.push_back(std::move(states));
  }
  if (state_col < 0) {
    g.states.clear();
    // `switchdyn generate` writes the states beside the paths: X.csv and X.sampleK.csv take
    // theirs from X.states.csv (columns "state" and "sampleK_state").
    const fs::path file(path);
    std::string stem = file.stem().string(), column = "state";
    const size_t dot = stem.rfind(".sample");
    if (dot != std::string::npos) {
      column = stem.substr(dot + 1) + "_state";
      stem = stem.substr(0, dot);
    }
    const fs::path beside = file.parent_path() / (stem + ".states.csv");
    std::error_code ec;
    if (g.samples.size() == 1 && fs::exists(beside, ec)) {
      const Sequence table = read_csv_sequence(beside.string());
      const auto it = std::find(table.columns.begin(), table.columns.end(), column);
      if (it != table.columns.end() && table.num_frames() == g.samples[0].rows()) {
        std::vector<int> states;
        for (long t = 0; t < table.num_frames(); ++t) {
          const double v = table.values(t, it - table.columns.begin());
          states.push_back(std::isfinite(v) && v >= 0 ? static_cast<int>(v) : -1);
        }
        g.states.push_back(std::move(states));
      }
    }
  }
  if (g.samples.empty()) throw InputError(path + ": holds no rows");
  return g;
}

std::vector<int> column_indices(const std::vector<std::string>& columns, const std::vector<std::string>& names,
                                const std::string& what) {
  std::vector<int> out;
  for (const std::string& n : names) {
    const auto it = std::find(columns.begin(), columns.end(), n);
    if (it == columns.end()) {
      std::string known;
      for (size_t i = 0; i < columns.size() && i < 12; ++i) known += (i ? ", " : "") + columns[i];
      if (columns.size() > 12) known += ", ...";
      throw InputError(what + ": has no channel '" + n + "' (channels: " + known + ")");
    }
    out.push_back(static_cast<int>(it - columns.begin()));
  }
  return out;
}

}  // namespace switchdyn
