// libFuzzer target: C3D bytes. Only InputError may come out; every read is bounds-checked.
#include <cstddef>
#include <cstdint>
#include <string>

#include "datasets/c3d.h"
#include "datasets/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    switchdyn::C3dInfo info;
    switchdyn::parse_c3d(bytes, "fuzz.c3d", {}, &info);
  } catch (const switchdyn::InputError&) {
  }
  try {
    switchdyn::parse_label_xml(bytes, "fuzz.labels.xml");
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
