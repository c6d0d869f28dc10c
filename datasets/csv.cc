#include "datasets/csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <signal.h>
#include <unistd.h>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace fs = std::filesystem;

double missing_fraction(const Sequence& sequence) {
  if (sequence.values.size() == 0) return 0.0;
  return static_cast<double>(sequence.values.array().isNaN().count()) / sequence.values.size();
}

Sequence frames_of(const Sequence& sequence, int begin, int end, const std::string& suffix) {
  Sequence piece = sequence;
  piece.values = sequence.values.middleRows(begin, end - begin);
  piece.name = sequence.name + suffix;
  return piece;
}

Sequence concatenated(const std::vector<Sequence>& parts, const std::string& name) {
  if (parts.empty()) throw InputError(name + ": nothing to concatenate");
  Sequence whole = parts.front();
  whole.name = name;
  whole.source.clear();
  long frames = 0;
  for (const Sequence& part : parts) {
    const std::string where = part.source.empty() ? part.name : part.source;
    if (part.columns != whole.columns) throw InputError(where + ": its channels differ from " + parts.front().name + "'s");
    if (part.frame_rate != whole.frame_rate) throw InputError(where + ": its frame rate differs from " + parts.front().name + "'s");
    frames += part.num_frames();
  }
  whole.values.resize(frames, whole.num_channels());
  long row = 0;
  for (const Sequence& part : parts) {
    whole.values.middleRows(row, part.num_frames()) = part.values;
    row += part.num_frames();
  }
  return whole;
}

namespace {

std::string read_whole_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Splits text into lines, accepting LF, CRLF and bare CR endings.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string current;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      lines.push_back(current);
      current.clear();
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) lines.push_back(current);
  return lines;
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell.push_back(c);
    }
  }
  cells.push_back(cell);
  return cells;
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t");
  return s.substr(begin, end - begin + 1);
}

bool is_blank(const std::string& line) { return trim(line).empty(); }

// A CSV is text: a NUL byte means a binary file given a .csv name.
void reject_binary(const std::string& text, const std::string& path) {
  const size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw InputError(path + ": byte " + std::to_string(nul) + " is NUL: expected a text CSV file, found binary data");
  }
}

double parse_cell(const std::string& raw, const std::string& path, long line, const std::string& column) {
  const std::string cell = trim(raw);
  if (cell.empty() || cell == "NaN" || cell == "nan" || cell == "NA") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0') {
    throw InputError(located(path, line, "column '" + shown_cell(column) + "': expected a number, found '" + shown_cell(cell) + "'"));
  }
  if (!std::isfinite(value)) {
    throw InputError(located(path, line, "column '" + shown_cell(column) + "': value '" + shown_cell(cell) +
                                             "' is not finite (write missing values as an empty cell or NaN)"));
  }
  return value;
}

}  // namespace

Sequence read_csv_sequence(const std::string& path) {
  const std::string text = read_whole_file(path);
  reject_binary(text, path);
  const std::vector<std::string> lines = split_lines(text);
  size_t first = 0;
  while (first < lines.size() && is_blank(lines[first])) ++first;
  if (first == lines.size()) throw InputError(path + ": empty file, expected a header row of column names");

  Sequence sequence;
  sequence.source = path;
  sequence.name = fs::path(path).stem().string();
  for (const std::string& name : split_cells(lines[first])) sequence.columns.push_back(trim(name));
  for (size_t c = 0; c < sequence.columns.size(); ++c) {
    const std::string& name = sequence.columns[c];
    if (name.empty()) throw InputError(located(path, first + 1, "header: column " + std::to_string(c + 1) + " has no name"));
    char* end = nullptr;
    std::strtod(name.c_str(), &end);
    if (end != name.c_str() && *end == '\0') {
      throw InputError(located(path, first + 1, "header: expected column names, found the number '" + name + "' (the first row must name the columns)"));
    }
  }
  const size_t width = sequence.columns.size();

  std::vector<double> values;
  long rows = 0;
  for (size_t i = first + 1; i < lines.size(); ++i) {
    if (is_blank(lines[i])) continue;
    const std::vector<std::string> cells = split_cells(lines[i]);
    const long line_number = static_cast<long>(i) + 1;
    if (cells.size() != width) {
      throw InputError(located(path, line_number, "expected " + std::to_string(width) + " values (as in the header), found " +
                                                      std::to_string(cells.size())));
    }
    for (size_t c = 0; c < width; ++c) values.push_back(parse_cell(cells[c], path, line_number, sequence.columns[c]));
    ++rows;
  }
  if (rows == 0) throw InputError(path + ": no data rows after the header");
  sequence.values = Eigen::Map<RowMatrix>(values.data(), rows, static_cast<long>(width));
  return sequence;
}

namespace {

// The temporary files of earlier writes of `target` whose process is gone (killed inside a
// write, e.g. by SIGKILL): ".NAME.tmpPID" beside it with no process PID.
void remove_stale_temporaries(const fs::path& target) {
  const std::string prefix = "." + target.filename().string() + ".tmp";
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (::kill(pid, 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove(it->path(), ignored);
    }
  }
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& contents) {
  const fs::path target(path);
  const fs::path temporary = target.parent_path() / ("." + target.filename().string() + ".tmp" + std::to_string(::getpid()));
  remove_stale_temporaries(target);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot be opened for writing");
    out << contents;
    out.flush();
    if (!out) {
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw std::runtime_error(path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(temporary, target, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw std::runtime_error(path + ": cannot be written (" + ec.message() + ")");
  }
}

void write_csv(const std::string& path, const std::vector<std::string>& header, const RowMatrix& values) {
  if (static_cast<long>(header.size()) != values.cols()) {
    throw std::logic_error("write_csv: header has " + std::to_string(header.size()) + " names for " +
                           std::to_string(values.cols()) + " columns");
  }
  std::string text;
  text.reserve(static_cast<size_t>(values.size()) * 12 + 64);
  for (size_t c = 0; c < header.size(); ++c) text += (c ? "," : "") + header[c];
  text += '\n';
  char buffer[32];
  for (long r = 0; r < values.rows(); ++r) {
    for (long c = 0; c < values.cols(); ++c) {
      if (c) text += ',';
      const double v = values(r, c);
      if (std::isnan(v)) continue;
      if (std::isinf(v)) {  // an empty cell would read back as missing: refuse rather than misreport
        throw std::runtime_error(path + ": row " + std::to_string(r + 1) + ", column '" + header[c] +
                                 "': refusing to write an infinite value");
      }
      std::snprintf(buffer, sizeof buffer, "%.10g", v);
      text += buffer;
    }
    text += '\n';
  }
  write_file_atomically(path, text);
}

std::vector<std::string> expand_data_paths(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const std::string& path : paths) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path + ": no such file or folder");
    if (!fs::is_directory(path, ec)) {
      files.push_back(path);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file() && entry.path().extension() == ".csv") found.push_back(entry.path().string());
    }
    if (found.empty()) throw InputError(path + ": folder holds no .csv files");
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace switchdyn
