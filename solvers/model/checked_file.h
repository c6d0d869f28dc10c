#pragma once
// What model files and checkpoints share: their checksum, and reading one whole with errors that
// say which kind of file was missing or unreadable.

#include <cstdint>
#include <string>

namespace switchdyn {

// 64-bit FNV-1a of the bytes.
uint64_t fnv1a64(const std::string& text);

// The file's bytes; InputError "PATH: no such KIND", "... is a folder, expected a KIND" or
// "... cannot open the KIND" (KIND e.g. "model file").
std::string read_checked_file(const std::string& path, const std::string& kind);

}  // namespace switchdyn
