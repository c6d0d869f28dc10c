// libFuzzer target: BVH text. Bad input must end in InputError; anything else (a crash, a
// sanitizer report, another exception, a hang) is a bug in the reader.
#include <cstddef>
#include <cstdint>
#include <string>

#include "datasets/bvh.h"
#include "datasets/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    switchdyn::parse_bvh(text, "fuzz.bvh");
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
