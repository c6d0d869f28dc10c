// libFuzzer target: .npy bytes. Only InputError may come out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "datasets/errors.h"
#include "datasets/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    switchdyn::parse_npy(bytes, "fuzz.npy");
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
