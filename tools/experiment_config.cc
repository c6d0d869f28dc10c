#include "tools/experiment_config.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "datasets/errors.h"

namespace switchdyn {
namespace fs = std::filesystem;

std::vector<uint64_t> DatasetSpec::seeds_or(const std::vector<uint64_t>& fallback) const {
  if (!has("seeds")) return fallback;
  std::vector<uint64_t> out;
  for (const std::string& v : fields.at("seeds")) out.push_back(std::stoull(v));
  return out;
}

ExperimentConfig read_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the experiment config");
  ExperimentConfig config;
  const std::set<std::string> known = {"train", "test", "holdout", "states", "latent", "lags", "skeleton", "fps", "labels",
                                       "simulate", "frames", "hide", "hide_gap", "joints", "root_relative", "sequence",
                                       "first_frame", "protocol", "coordinates", "recording", "seeds"};
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line = line.substr(0, hash);
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    if (key.front() == '[') {
      const size_t open = line.find('['), close = line.rfind(']');
      if (close == std::string::npos || close <= open + 1) {
        throw InputError(located(path, number, "expected [name], found '" + line + "'"));
      }
      config.datasets.push_back({line.substr(open + 1, close - open - 1), {}, number});
      continue;
    }
    std::vector<std::string> values;
    for (std::string v; words >> v;) values.push_back(v);
    if (values.empty()) throw InputError(located(path, number, "'" + key + "' needs a value"));
    if (key == "seeds" && config.datasets.empty()) {
      config.seeds.clear();
      for (const std::string& v : values) config.seeds.push_back(std::stoull(v));
      continue;
    }
    if (config.datasets.empty()) throw InputError(located(path, number, "'" + key + "' before the first [dataset]"));
    if (!known.count(key)) throw InputError(located(path, number, "unknown key '" + key + "'"));
    // Paths are relative to the config file's folder.
    auto resolve = [&](std::string* v) {
      if (fs::path(*v).is_relative()) *v = (fs::path(path).parent_path() / *v).lexically_normal().string();
    };
    if (key == "train" || key == "test" || key == "skeleton") {
      for (std::string& v : values) resolve(&v);
    }
    if (key == "seeds") {
      for (const std::string& v : values) {
        if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos) {
          throw InputError(located(path, number, "seeds: expected non-negative integers, got '" + v + "'"));
        }
      }
    }
    if (key == "recording") {
      // "recording PATH [SKELETON]", one line per recording, each followed by an empty entry.
      if (values.size() > 2) throw InputError(located(path, number, "'recording' expects PATH [SKELETON]"));
      for (std::string& v : values) resolve(&v);
      auto& all = config.datasets.back().fields[key];
      all.insert(all.end(), values.begin(), values.end());
      all.push_back("");
      continue;
    }
    if (key == "sequence") {
      // "sequence LABEL PATH [LABEL PATH...]", one line per sequence: kept one after another,
      // each line's pairs followed by an empty entry.
      if (values.size() % 2 != 0) throw InputError(located(path, number, "'sequence' expects LABEL PATH pairs"));
      for (size_t i = 1; i < values.size(); i += 2) resolve(&values[i]);
      auto& all = config.datasets.back().fields[key];
      all.insert(all.end(), values.begin(), values.end());
      all.push_back("");
      continue;
    }
    config.datasets.back().fields[key] = values;
  }
  if (config.datasets.empty()) throw InputError(path + ": no [dataset] blocks");
  return config;
}

std::string median_range(std::vector<double> v, const char* format) {
  if (v.empty()) return "–";
  std::sort(v.begin(), v.end());
  char buffer[128], lo[32], hi[32], mid[32];
  std::snprintf(mid, sizeof mid, format, v[v.size() / 2]);
  std::snprintf(lo, sizeof lo, format, v.front());
  std::snprintf(hi, sizeof hi, format, v.back());
  std::snprintf(buffer, sizeof buffer, "%s (%s–%s)", mid, lo, hi);
  return buffer;
}

}  // namespace switchdyn
