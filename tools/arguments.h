#pragma once
// Command-line options of the form `--name value [value...]` or `--flag`, checked against
// the options a command accepts; every error names the option and what was expected.

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace switchdyn {

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& message) : std::runtime_error(message) {}
};

class Arguments {
 public:
  // valued: options that take one or more values; flags: options that take none.
  Arguments(const std::vector<std::string>& tokens, const std::set<std::string>& valued, const std::set<std::string>& flags);

  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::vector<std::string> list(const std::string& name) const;  // every value given
  std::string text(const std::string& name) const;                // required, one value
  std::string text_or(const std::string& name, const std::string& fallback) const;
  long integer_or(const std::string& name, long fallback, long min, long max) const;
  double number_or(const std::string& name, double fallback, double min, double max) const;

 private:
  std::string single(const std::string& name) const;
  std::map<std::string, std::vector<std::string>> values_;
};

}  // namespace switchdyn
