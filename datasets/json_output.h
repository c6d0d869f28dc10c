#pragma once
// The JSON files the commands write (metrics.json, label_scores.json): documents built with
// nlohmann::json, keys in the order they are set. JSON has no NaN or infinity: nlohmann writes a
// non-finite number as null, which is what an undefined score is.

#include <nlohmann/json.hpp>

#include <string>

namespace switchdyn {

using Json = nlohmann::ordered_json;

// The file's text: two-space indents and a final newline.
inline std::string json_text(const Json& json) { return json.dump(2) + "\n"; }

}  // namespace switchdyn
