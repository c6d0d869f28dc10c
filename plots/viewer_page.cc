#include "plots/viewer_page.h"

#include <cmath>
#include <cstdio>

#include "datasets/errors.h"
#include "datasets/preprocess.h"
#include "plots/motion_inputs.h"
#include "plots/palette.h"

namespace switchdyn {

extern const char* const kViewerTemplate;

namespace {

// A JSON string that is also safe inside a <script> element ("</" never appears).
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '<' || c == '>' || c == '&' || c < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", c);
      out += escaped;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.5g", v);
  out += text;
}

bool is_pairs(const std::vector<std::string>& columns) { return columns.size() % 2 == 0 && !columns.empty(); }

}  // namespace

ViewerScene scene_skeleton_from(const Sequence& s) {
  ViewerScene scene;
  if (has_xyz_triplets(s.columns)) {
    for (size_t c = 0; c < s.columns.size(); c += 3) scene.joints.push_back(s.columns[c].substr(0, s.columns[c].size() - 2));
    if (s.joints.size() == scene.joints.size() && s.joint_parent.size() == s.joints.size()) scene.parents = s.joint_parent;
    scene.up_axis = scene.parents.empty() ? 2 : 1;
    return scene;
  }
  if (!is_pairs(s.columns)) {
    throw InputError((s.source.empty() ? s.name : s.source) +
                     ": the viewer draws x/y/z triplets (<name>_x,_y,_z) or 2-D points (channel pairs); this data has " +
                     std::to_string(s.columns.size()) + " channels");
  }
  const bool named_pairs = has_xy_pairs(s.columns);  // keypoints: <part>_x,<part>_y
  for (size_t c = 0; c < s.columns.size(); c += 2) {
    scene.joints.push_back(named_pairs ? s.columns[c].substr(0, s.columns[c].size() - 2) : s.columns[c] + "," + s.columns[c + 1]);
  }
  scene.planar = true;
  scene.up_axis = 1;
  return scene;
}

RowMatrix viewer_points(const Sequence& reference, const std::vector<std::string>& columns, const RowMatrix& values,
                        const std::string& what) {
  const std::vector<int> index = column_indices(columns, reference.columns, what);
  const bool planar = !has_xyz_triplets(reference.columns);
  // Image rows grow downwards: drawn with y negated, the animal is upright as in its video.
  const double y_sign = planar && reference.image_coordinates ? -1.0 : 1.0;
  const long points = planar ? reference.num_channels() / 2 : reference.num_channels() / 3;
  RowMatrix out(values.rows(), 3 * points);
  for (long t = 0; t < values.rows(); ++t) {
    for (long j = 0; j < points; ++j) {
      if (planar) {
        out(t, 3 * j) = values(t, index[2 * j]);
        out(t, 3 * j + 1) = y_sign * values(t, index[2 * j + 1]);
        out(t, 3 * j + 2) = 0.0;
      } else {
        for (int k = 0; k < 3; ++k) out(t, 3 * j + k) = values(t, index[3 * j + k]);
      }
    }
  }
  return out;
}

std::string viewer_html(const ViewerScene& scene) {
  std::string json = "{\"title\":" + json_string(scene.title) + ",\"joints\":[";
  for (size_t j = 0; j < scene.joints.size(); ++j) json += (j ? "," : "") + json_string(scene.joints[j]);
  json += "],\"parents\":[";
  for (size_t j = 0; j < scene.parents.size(); ++j) json += (j ? "," : "") + std::to_string(scene.parents[j]);
  json += "],\"up\":" + std::to_string(scene.up_axis) + ",\"planar\":" + (scene.planar ? "true" : "false") + ",\"fps\":";
  append_number(json, scene.frame_rate > 0 ? scene.frame_rate : 30.0);
  int num_states = scene.num_states;
  for (const ViewerMotion& m : scene.motions) for (int s : m.states) num_states = std::max(num_states, s + 1);
  json += ",\"stateColours\":[";
  for (int s = 0; s < std::max(num_states, 1); ++s) json += (s ? "," : "") + json_string(state_colour(s).hex());
  json += "],\"motions\":[";
  for (size_t i = 0; i < scene.motions.size(); ++i) {
    const ViewerMotion& m = scene.motions[i];
    const Rgb colour = m.kind == "predicted" ? predicted_colour() : m.kind == "generated" ? generated_colour() : observed_colour();
    json += std::string(i ? "," : "") + "{\"label\":" + json_string(m.label) + ",\"kind\":" + json_string(m.kind) +
            ",\"colour\":" + json_string(colour.hex()) + ",\"frames\":" + std::to_string(m.positions.rows()) + ",\"states\":[";
    for (size_t t = 0; t < m.states.size(); ++t) json += (t ? "," : "") + std::to_string(m.states[t]);
    json += "],\"positions\":[";
    for (long t = 0; t < m.positions.rows(); ++t) {
      for (long c = 0; c < m.positions.cols(); ++c) {
        if (t || c) json += ',';
        append_number(json, m.positions(t, c));
      }
    }
    json += "]}";
  }
  json += "]}";
  std::string page = kViewerTemplate;
  const std::string marker = "/*SWITCHDYN_SCENE*/";
  const size_t at = page.find(marker);
  if (at == std::string::npos) throw std::logic_error("viewer template lacks its data marker");
  page.replace(at, marker.size(), json);
  return page;
}

}  // namespace switchdyn
