#pragma once
// Outputs that appear only when complete. A results folder is written under a hidden staging
// folder inside it and moved into place by commit(); a run that fails before then leaves the
// older results (or nothing) and no half-written sequence folder. An interrupted process
// leaves at most the hidden `.switchdyn-partial-PID` folder, never a visible partial result.

#include <string>
#include <vector>

namespace switchdyn {

class StagedFolder {
 public:
  // target: the results folder (created when missing); option: the option that named it, for
  // messages ("--out"). Throws InputError when target exists as a file or cannot be created.
  StagedFolder(const std::string& target, const std::string& option);
  ~StagedFolder();  // without commit(): removes the staging folder (and target if it made it)
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  const std::string& path() const { return staging_; }  // write the results here
  // Moves every entry of the staging folder into target, replacing entries of the same name.
  void commit();

 private:
  std::string target_, staging_;
  bool created_target_ = false;
  bool committed_ = false;
};

// Checks, before a long computation, that `path` can be written as a file: its folder exists
// and is writable, and it is not a folder itself. InputError naming `option` otherwise.
void check_output_file(const std::string& path, const std::string& option);

}  // namespace switchdyn
