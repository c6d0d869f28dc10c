#include "datasets/frame_labels.h"

#include <algorithm>
#include <cstdlib>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

// A cell without surrounding blanks and one pair of surrounding double quotes.
std::string_view unquoted(std::string_view cell) {
  cell = trim_view(cell);
  if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') cell = trim_view(cell.substr(1, cell.size() - 2));
  return cell;
}

// "+7", "07" and "7" name one label: integers are named by their value.
bool is_integer(std::string_view cell) {
  const size_t digits = (!cell.empty() && (cell[0] == '-' || cell[0] == '+')) ? 1 : 0;
  return cell.size() > digits && std::all_of(cell.begin() + digits, cell.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string label_name(std::string_view cell) {
  if (!is_integer(cell) || cell.size() > 18) return std::string(cell);
  return std::to_string(std::strtoll(std::string(cell).c_str(), nullptr, 10));
}

void require_one_column(std::string_view text, const std::string& path, long line, const std::string& what) {
  const long commas = std::count(text.begin(), text.end(), ',');
  if (commas > 0) {
    throw InputError(located(path, line, what + ": expected one column (a label per frame), found " + std::to_string(commas + 1)));
  }
}

// The first non-blank line is the header: a column name, never a number (a file whose first
// row is a label would silently lose that frame).
size_t check_header(const std::vector<TextLine>& lines, const std::string& path) {
  size_t first = 0;
  while (first < lines.size() && trim_view(lines[first].text).empty()) ++first;
  if (first == lines.size()) throw InputError(located(path, 0, "empty file, expected a header row such as 'label'"));
  const TextLine& header = lines[first];
  require_one_column(header.text, path, header.number, "header");
  double number = 0;
  const std::string cell(unquoted(header.text));
  if (parse_number(cell, &number)) {
    throw InputError(located(path, header.number, "header: expected a column name such as 'label', found the number '" + cell + "'"));
  }
  return first;
}

}  // namespace

int LabelSet::id_of(const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it != names.end()) return static_cast<int>(it - names.begin());
  names.push_back(name);
  return size() - 1;
}

std::vector<int> read_label_column(const std::string& path, LabelSet* labels) {
  const std::string text = read_file_bytes(path);
  if (text.find('\0') != std::string::npos) throw InputError(located(path, 0, "holds a NUL byte: expected a text CSV file"));
  const std::vector<TextLine> lines = split_text_lines(text);
  const size_t header = check_header(lines, path);
  std::vector<int> ids;
  ids.reserve(lines.size() - header - 1);
  for (size_t i = header + 1; i < lines.size(); ++i) {
    require_one_column(lines[i].text, path, lines[i].number, "row");
    const std::string_view cell = unquoted(lines[i].text);
    ids.push_back(cell.empty() ? kUnlabelled : labels->id_of(label_name(cell)));
  }
  return ids;
}

void check_label_count(const std::string& path, const std::vector<int>& frame_labels,
                       const std::string& sequence_name, int num_frames) {
  if (static_cast<long>(frame_labels.size()) == num_frames) return;
  throw InputError(located(path, 0, std::to_string(frame_labels.size()) + " labels, but sequence " + sequence_name + " has " +
                                        std::to_string(num_frames) + " frames (labels count frames as the model sees "
                                        "them, after any resampling to its frame rate)"));
}

}  // namespace switchdyn
