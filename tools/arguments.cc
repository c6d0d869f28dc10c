#include "tools/arguments.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace switchdyn {
namespace {

std::string shortest(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

}  // namespace

Arguments::Arguments(const std::vector<std::string>& tokens, const std::set<std::string>& valued,
                     const std::set<std::string>& flags) {
  std::string current;
  for (const std::string& token : tokens) {
    if (token.rfind("--", 0) == 0 && token.size() > 2) {
      std::string name = token;
      std::string inline_value;
      const bool has_inline = name.find('=') != std::string::npos;
      if (has_inline) {
        inline_value = name.substr(name.find('=') + 1);
        name = name.substr(0, name.find('='));
      }
      if (!valued.count(name) && !flags.count(name)) throw UsageError("unknown option " + name + " (see --help)");
      if (valued.count(name) && flags.count(name)) throw std::logic_error("option " + name + " is both valued and a flag");
      if (values_.count(name)) throw UsageError("option " + name + " given twice");
      values_[name];
      current = flags.count(name) ? "" : name;
      if (has_inline) {
        if (flags.count(name)) throw UsageError("option " + name + " takes no value");
        values_[name].push_back(inline_value);
      }
      continue;
    }
    if (current.empty()) throw UsageError("unexpected argument '" + token + "' (values follow an option such as --data)");
    values_[current].push_back(token);
  }
  for (const auto& [name, list] : values_) {
    if (valued.count(name) && list.empty()) throw UsageError("option " + name + " needs a value");
  }
}

std::vector<std::string> Arguments::list(const std::string& name) const {
  auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Arguments::single(const std::string& name) const {
  const auto& v = values_.at(name);
  if (v.size() != 1) throw UsageError("option " + name + " takes one value, got " + std::to_string(v.size()));
  return v.front();
}

std::string Arguments::text(const std::string& name) const {
  if (!has(name)) throw UsageError("missing required option " + name);
  return single(name);
}

std::string Arguments::text_or(const std::string& name, const std::string& fallback) const {
  return has(name) ? single(name) : fallback;
}

long Arguments::integer_or(const std::string& name, long fallback, long min, long max) const {
  if (!has(name)) return fallback;
  const std::string v = single(name);
  char* end = nullptr;
  const long value = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0') throw UsageError(name + ": expected an integer, got '" + v + "'");
  if (value < min || value > max) {
    throw UsageError(name + ": expected an integer in " + std::to_string(min) + ".." + std::to_string(max) + ", got " + v);
  }
  return value;
}

double Arguments::number_or(const std::string& name, double fallback, double min, double max) const {
  if (!has(name)) return fallback;
  const std::string v = single(name);
  char* end = nullptr;
  const double value = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(value)) throw UsageError(name + ": expected a number, got '" + v + "'");
  if (value < min || value > max) {
    throw UsageError(name + ": expected a number in [" + shortest(min) + ", " + shortest(max) + "], got " + v);
  }
  return value;
}

}  // namespace switchdyn
