#pragma once
// Error types shared by the library. Bad input (a file, a field, an option value) is an
// InputError; the CLI maps it to exit code 2. Anything else that fails at run time is a
// std::runtime_error (exit code 1).

#include <stdexcept>
#include <string>

namespace switchdyn {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "FILE:LINE: message" (line omitted when 0), the form every reader reports errors in.
inline std::string located(const std::string& file, long line, const std::string& message) {
  return line > 0 ? file + ":" + std::to_string(line) + ": " + message : file + ": " + message;
}

}  // namespace switchdyn
