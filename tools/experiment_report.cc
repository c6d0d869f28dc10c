#include "tools/experiment_report.h"

#include <sstream>
#include <utility>
#include <vector>

namespace switchdyn {
namespace {

// (heading line, section text including the heading) pairs, in order; text before the first
// heading is a section with an empty heading.
std::vector<std::pair<std::string, std::string>> sections_of(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("### ", 0) == 0 || out.empty()) out.push_back({line.rfind("### ", 0) == 0 ? line : "", ""});
    out.back().second += line + "\n";
  }
  return out;
}

}  // namespace

std::string merge_generated_sections(const std::string& existing, const std::string& generated) {
  const size_t marker = existing.find(kGeneratedMarker);
  if (marker == std::string::npos) return generated;
  const size_t body = existing.find('\n', marker);
  const std::string prose = existing.substr(0, body == std::string::npos ? existing.size() : body + 1);
  auto merged = sections_of(body == std::string::npos ? "" : existing.substr(body + 1));
  for (const auto& [heading, text] : sections_of(generated)) {
    if (heading.empty()) continue;  // the report's preamble: the prose above the marker says it
    bool replaced = false;
    for (auto& section : merged) {
      if (section.first == heading) {
        section.second = text;
        replaced = true;
      }
    }
    if (!replaced) merged.push_back({heading, text});
  }
  std::string out = prose;
  for (const auto& section : merged) out += section.second;
  return out;
}

}  // namespace switchdyn
