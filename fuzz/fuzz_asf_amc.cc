// libFuzzer target: ASF skeleton and AMC motion. The input is "ASF text \0 AMC text"; without
// a NUL it is tried both as an ASF (posed by a fixed AMC frame) and as an AMC (against a fixed
// skeleton). Only InputError may come out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "datasets/asf_amc.h"
#include "datasets/errors.h"

namespace {

const char kSkeleton[] =
    ":units\n  length 0.45\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n"
    "  orientation 0 0 0\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 2\n    axis 0 0 20 XYZ\n"
    "    dof rx ry rz\n  end\n  begin\n    name b\n    direction 1 0 0\n    length 1\n    axis 0 0 90 ZYX\n    dof rx l\n"
    "  end\n:hierarchy\n  begin\n    root a\n    a b\n  end\n";
const char kFrame[] = ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3 10 20 30\na 5 6 7\n";

void pose(const std::string& asf, const std::string& amc) {
  try {
    const switchdyn::AsfSkeleton skeleton = switchdyn::parse_asf(asf, "fuzz.asf");
    switchdyn::parse_amc(amc, "fuzz.amc", skeleton);
  } catch (const switchdyn::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const size_t split = input.find('\0');
  if (split != std::string::npos) {
    pose(input.substr(0, split), input.substr(split + 1));
  } else {
    pose(input, kFrame);
    pose(kSkeleton, input);
  }
  return 0;
}
