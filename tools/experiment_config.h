#pragma once
// The experiment config (`switchdyn experiment --config FILE`): "[name]" blocks of "key value..."
// lines, one block a dataset; and the table cell every block's rows share.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace switchdyn {

// One [dataset] block of the config.
struct DatasetSpec {
  std::string name;
  std::map<std::string, std::vector<std::string>> fields;
  long line = 0;

  bool has(const std::string& key) const { return fields.count(key) > 0; }
  std::string text(const std::string& key, const std::string& fallback) const {
    return has(key) ? fields.at(key).front() : fallback;
  }
  double number(const std::string& key, double fallback) const { return has(key) ? std::stod(fields.at(key).front()) : fallback; }
  // The block's own `seeds` line where it has one (slow blocks run fewer), else the config's.
  std::vector<uint64_t> seeds_or(const std::vector<uint64_t>& fallback) const;
};

struct ExperimentConfig {
  std::vector<uint64_t> seeds = {0, 1, 2};
  std::vector<DatasetSpec> datasets;
};

// Paths in the config are resolved against its folder. InputError naming the line on an
// unknown key, a key without a value or a key before the first block.
ExperimentConfig read_config(const std::string& path);

// "median (min–max)" of v with printf format `format`; "–" when empty.
std::string median_range(std::vector<double> v, const char* format);

}  // namespace switchdyn
