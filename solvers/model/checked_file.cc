#include "solvers/model/checked_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "datasets/errors.h"

namespace switchdyn {

uint64_t fnv1a64(const std::string& text) {
  uint64_t hash = 1469598103934665603ULL;
  for (unsigned char c : text) hash = (hash ^ c) * 1099511628211ULL;
  return hash;
}

std::string read_checked_file(const std::string& path, const std::string& kind) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such " + kind);
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + kind);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace switchdyn
