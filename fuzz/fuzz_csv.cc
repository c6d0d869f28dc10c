// libFuzzer target: CSV sequences. read_csv_sequence takes a path, so each input goes through
// a scratch file of this process. Only InputError may come out.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "datasets/csv.h"
#include "datasets/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/switchdyn_fuzz_csv_" + std::to_string(::getpid()) + ".csv";
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) return 0;
  std::fwrite(data, 1, size, file);
  std::fclose(file);
  try {
    switchdyn::read_csv_sequence(path);
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
