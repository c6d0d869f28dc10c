#include "datasets/output_folder.h"

#include <unistd.h>

#include <filesystem>

#include "datasets/errors.h"

namespace switchdyn {
namespace fs = std::filesystem;

StagedFolder::StagedFolder(const std::string& target, const std::string& option) : target_(target) {
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec)) {
    throw InputError(option + ": " + target + " exists and is not a folder (expected a results folder)");
  }
  if (!fs::exists(target, ec)) {
    created_target_ = fs::create_directories(target, ec);
    if (ec) throw InputError(option + ": cannot create the folder " + target + " (" + ec.message() + ")");
  }
  if (::access(target.c_str(), W_OK) != 0) throw InputError(option + ": the folder " + target + " is not writable");
  staging_ = (fs::path(target) / (".switchdyn-partial-" + std::to_string(::getpid()))).string();
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) throw InputError(option + ": cannot create " + staging_ + " (" + ec.message() + ")");
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
  if (created_target_) fs::remove(target_, ec);  // only when empty: remove() does not recurse
}

void StagedFolder::commit() {
  std::vector<fs::path> entries;
  for (const auto& entry : fs::directory_iterator(staging_)) entries.push_back(entry.path());
  for (const fs::path& from : entries) {
    const fs::path to = fs::path(target_) / from.filename();
    std::error_code ec;
    fs::remove_all(to, ec);  // the older result of the same name
    fs::rename(from, to, ec);
    if (ec) throw std::runtime_error(to.string() + ": cannot be moved into place (" + ec.message() + ")");
  }
  std::error_code ec;
  fs::remove(staging_, ec);
  committed_ = true;
}

void check_output_file(const std::string& path, const std::string& option) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(option + ": " + path + " is a folder, expected a file name");
  fs::path folder = fs::path(path).parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, ec)) {
    throw InputError(option + ": " + path + ": the folder " + folder.string() + " does not exist");
  }
  if (::access(folder.c_str(), W_OK) != 0) throw InputError(option + ": " + path + ": the folder " + folder.string() + " is not writable");
}

}  // namespace switchdyn
