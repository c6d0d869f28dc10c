#include "plots/labels.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

double number_cell(const std::string& cell, const std::string& path, long line, const std::string& column) {
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (cell.empty() || *end != '\0' || !std::isfinite(v)) {
    throw InputError(located(path, line, "column '" + column + "': expected a number, found '" + cell + "'"));
  }
  return v;
}

}  // namespace

std::vector<std::string> read_frame_labels(const std::string& path, int num_frames, double frame_rate) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": no such file or it cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": is empty (expected a header row)");
  const std::vector<std::string> header = split_csv_cells(line);
  auto find = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  const int label = find("label"), frame = find("frame");
  int start = find("start"), end = find("end");
  bool seconds = false;
  if (start < 0 && end < 0) {
    start = find("start_s");
    end = find("end_s");
    seconds = start >= 0;
  }
  if (label < 0 || (frame < 0 && (start < 0 || end < 0))) {
    throw InputError(located(path, 1, "expected a header 'frame,label', 'start,end,label' or 'start_s,end_s,label'"));
  }
  if (seconds && !(frame_rate > 0)) {
    throw InputError(path + ": labels in seconds need the frame rate of the states (give --model or --fps)");
  }
  std::vector<std::string> labels(std::max(0, num_frames));
  for (long number = 2; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::vector<std::string> cells = split_csv_cells(line);
    const int needed = std::max({label, frame, start, end}) + 1;
    if (static_cast<int>(cells.size()) < needed) {
      throw InputError(located(path, number, "expected " + std::to_string(needed) + " cells, found " + std::to_string(cells.size())));
    }
    long first, last;
    if (frame >= 0) {
      first = std::lround(number_cell(cells[frame], path, number, "frame"));
      last = first + 1;
    } else {
      const double a = number_cell(cells[start], path, number, header[start]);
      const double b = number_cell(cells[end], path, number, header[end]);
      first = std::lround(seconds ? a * frame_rate : a);
      last = std::lround(seconds ? b * frame_rate : b);
      if (last < first) throw InputError(located(path, number, "a segment's end comes before its start"));
    }
    for (long t = std::max(0L, first); t < std::min<long>(last, num_frames); ++t) labels[t] = cells[label];
  }
  return labels;
}

}  // namespace switchdyn
