// libFuzzer target: the keypoint-tracker text readers. The first byte picks DeepLabCut CSV,
// anipose CSV or the pickled column names of DeepLabCut's .h5 tables, and the confidence
// threshold and --individual; the rest is the file. Only InputError may come out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "datasets/errors.h"
#include "datasets/keypoints.h"
#include "datasets/pickle_columns.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  switchdyn::KeypointOptions options;
  options.min_confidence = (data[0] >> 2) % 4 == 0 ? -1.0 : 0.25 * ((data[0] >> 2) % 4);
  if (data[0] & 0x40) options.individual = "m1";
  try {
    switch (data[0] % 3) {
      case 0: switchdyn::parse_deeplabcut_csv(text, "fuzz.csv", options); break;
      case 1: switchdyn::parse_anipose_csv(text, "fuzz.csv", options); break;
      default: switchdyn::parse_pickled_column_tuples(text, "fuzz.h5: attribute"); break;
    }
    switchdyn::looks_like_deeplabcut_csv(text);
    switchdyn::looks_like_anipose_csv(text);
  } catch (const switchdyn::InputError&) {
  }
  return 0;
}
