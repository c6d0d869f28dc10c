// libFuzzer target: the whole pipeline (fit, infer both protocols, segment, impute, forecast) on
// the small data set each input decodes to (fuzz/pipeline_case.h). A broken property aborts,
// so libFuzzer keeps the input; crashes and sanitizer reports are found as they are.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz/pipeline_case.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string dir = "/tmp/switchdyn_fuzz_pipeline_" + std::to_string(::getpid());
  try {
    switchdyn::run_pipeline_case(switchdyn::decode_pipeline_case(data, size), dir);
  } catch (const switchdyn::PipelineViolation& e) {
    std::fprintf(stderr, "pipeline property violated: %s\n", e.what());
    std::abort();
  }
  return 0;
}
