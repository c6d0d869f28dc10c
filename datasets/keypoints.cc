#include "datasets/keypoints.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>

#include "datasets/errors.h"
#include "datasets/text_scan.h"

namespace switchdyn {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// DeepLabCut's own default pcutoff (config.yaml), below which its plots hide a point.
constexpr double kDeepLabCutMinLikelihood = 0.6;
// Frame numbers (anipose's fnum) beyond this are not a recording's.
constexpr long kMaxFrames = 100000000;

std::string stem_of(const std::string& file) { return std::filesystem::path(file).stem().string(); }

// The non-blank lines of a text file, with their numbers. A NUL byte means binary data.
std::vector<TextLine> csv_lines(const std::string& text, const std::string& file) {
  const size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw InputError(file + ": byte " + std::to_string(nul) + " is NUL: expected a text CSV file, found binary data");
  }
  std::vector<TextLine> lines;
  for (const TextLine& line : split_text_lines(text)) {
    if (!trim_view(line.text).empty()) lines.push_back(line);
  }
  return lines;
}

double cell_value(const std::string& cell, const std::string& file, long line, const std::string& column) {
  if (cell.empty() || cell == "NaN" || cell == "nan" || cell == "NA") return kNaN;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0') {
    throw InputError(located(file, line, "column " + column + ": expected a number, found '" + shown_cell(cell) + "'"));
  }
  if (!std::isfinite(value)) {
    throw InputError(located(file, line, "column " + column + ": value '" + shown_cell(cell) + "' is not finite (write missing values as an empty cell or NaN)"));
  }
  return value;
}

// Where one body part's values sit in the file's columns (-1: absent).
struct PartColumns {
  std::string individual, part;
  long axis[3] = {-1, -1, -1};
  long score = -1;
};

int axis_of(const std::string& coord) { return coord == "x" ? 0 : coord == "y" ? 1 : coord == "z" ? 2 : -1; }

std::string where(const PartColumns& p) {
  return "body part '" + shown_cell(p.part) + "'" + (p.individual.empty() ? "" : " of individual '" + shown_cell(p.individual) + "'");
}

// Checks the parts' columns and builds the tracks' layout: every part has x and y, all or none z.
int check_parts(const std::vector<PartColumns>& parts, const std::string& file) {
  if (parts.empty()) throw InputError(file + ": the header names no body parts");
  const bool three_d = parts.front().axis[2] >= 0;
  for (const PartColumns& p : parts) {
    for (int k = 0; k < 2; ++k) {
      if (p.axis[k] < 0) throw InputError(file + ": " + where(p) + " has no " + (k ? "y" : "x") + " column");
    }
    if ((p.axis[2] >= 0) != three_d) {
      throw InputError(file + ": " + where(p) + (three_d ? " has no z column, but " : " has a z column, but ") + where(parts.front()) +
                       (three_d ? " has one (2-D and 3-D parts mixed)" : " has none (2-D and 3-D parts mixed)"));
    }
  }
  return three_d ? 3 : 2;
}

// Gathers the values of parts into tracks, one per individual in order of first appearance;
// row r of `values` is frame frame_of_row[r].
KeypointTable table_of(const std::vector<PartColumns>& parts, int dims, const RowMatrix& values, const std::vector<long>& frame_of_row,
                       long frames, KeypointFormat format, const std::string& file) {
  KeypointTable table;
  table.format = format;
  table.file = file;
  table.dims = dims;
  std::map<std::string, size_t> track_of;
  std::vector<std::vector<const PartColumns*>> members;
  for (const PartColumns& p : parts) {
    const auto [it, fresh] = track_of.emplace(p.individual, table.tracks.size());
    if (fresh) {
      table.tracks.emplace_back();
      table.tracks.back().individual = p.individual;
      members.emplace_back();
    }
    members[it->second].push_back(&p);
  }
  for (size_t t = 0; t < table.tracks.size(); ++t) {
    KeypointTrack& track = table.tracks[t];
    const long count = static_cast<long>(members[t].size());
    track.coordinates = RowMatrix::Constant(frames, dims * count, kNaN);
    track.confidence = RowMatrix::Constant(frames, count, kNaN);
    for (long j = 0; j < count; ++j) {
      const PartColumns& p = *members[t][j];
      track.parts.push_back(p.part);
      track.scored.push_back(p.score >= 0);
      for (long r = 0; r < values.rows(); ++r) {
        for (int k = 0; k < dims; ++k) track.coordinates(frame_of_row[r], dims * j + k) = values(r, p.axis[k]);
        if (p.score >= 0) track.confidence(frame_of_row[r], j) = values(r, p.score);
      }
    }
  }
  return table;
}

RowMatrix as_matrix(const std::vector<std::vector<double>>& rows, size_t width) {
  RowMatrix m(static_cast<long>(rows.size()), static_cast<long>(width));
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t c = 0; c < width; ++c) m(static_cast<long>(r), static_cast<long>(c)) = rows[r][c];
  }
  return m;
}

std::vector<long> consecutive(long n) {
  std::vector<long> frames(static_cast<size_t>(n));
  for (long r = 0; r < n; ++r) frames[static_cast<size_t>(r)] = r;
  return frames;
}

std::string column_label(const PartColumns& p, const std::string& coord) {
  return "'" + shown_cell(p.individual.empty() ? p.part : p.individual + "/" + p.part) + " " + coord + "'";
}

// The body parts of DeepLabCut's columns (value columns only, index columns left out), and
// each column's label for messages.
std::vector<PartColumns> deeplabcut_parts(const std::vector<DeepLabCutColumn>& columns, const ColumnPlace& place,
                                          std::vector<std::string>* labels) {
  std::vector<PartColumns> parts;
  std::map<std::pair<std::string, std::string>, size_t> part_of;
  bool named = false;
  for (const DeepLabCutColumn& column : columns) named = named || !column.individual.empty();
  for (size_t c = 0; c < columns.size(); ++c) {
    const DeepLabCutColumn& column = columns[c];
    if (column.part.empty()) throw InputError(place(c, 2) + " names no body part");
    if (named && column.individual.empty()) throw InputError(place(c, 1) + " names no individual");
    const int axis = axis_of(column.coord);
    if (axis < 0 && column.coord != "likelihood") {
      throw InputError(place(c, 3) + ": expected coords x, y, z or likelihood, found '" + shown_cell(column.coord) + "'");
    }
    const auto [it, fresh] = part_of.emplace(std::make_pair(column.individual, column.part), parts.size());
    if (fresh) {
      parts.emplace_back();
      parts.back().individual = column.individual;
      parts.back().part = column.part;
    }
    PartColumns& p = parts[it->second];
    long& slot = axis >= 0 ? p.axis[axis] : p.score;
    if (slot >= 0) throw InputError(place(c, 3) + ": " + where(p) + " has '" + shown_cell(column.coord) + "' twice");
    slot = static_cast<long>(c);
  }
  if (labels) {
    labels->assign(columns.size(), "");
    for (size_t c = 0; c < columns.size(); ++c) {
      const PartColumns& p = parts[part_of.at({columns[c].individual, columns[c].part})];
      (*labels)[c] = column_label(p, columns[c].coord);
    }
  }
  return parts;
}

}  // namespace

double default_min_confidence(KeypointFormat format) {
  return format == KeypointFormat::kDeepLabCut ? kDeepLabCutMinLikelihood : 0.0;
}

const char* keypoint_format_name(KeypointFormat format) {
  switch (format) {
    case KeypointFormat::kDeepLabCut: return "DeepLabCut";
    case KeypointFormat::kAnipose: return "anipose";
    case KeypointFormat::kSleap: return "SLEAP";
  }
  return "keypoint";
}

std::string column_stem(const std::string& name) {
  std::string stem;
  for (char c : name) stem.push_back(c == ',' || c == ' ' || c == '\t' ? '_' : c);
  return stem;
}

std::vector<Sequence> keypoint_sequences(const KeypointTable& table, const KeypointOptions& options) {
  const double threshold = options.min_confidence >= 0 ? options.min_confidence : default_min_confidence(table.format);
  const bool named = table.tracks.size() > 1 || !table.tracks.front().individual.empty();
  if (!options.individual.empty() && !named) {
    throw InputError(table.file + ": --individual " + shown_cell(options.individual) + ": the file holds one unnamed individual (give no --individual)");
  }
  std::vector<Sequence> out;
  std::string names;
  for (const KeypointTrack& track : table.tracks) {
    names += (names.empty() ? "" : ", ") + track.individual;
    if (!options.individual.empty() && track.individual != options.individual) continue;
    Sequence s;
    s.source = table.file;
    s.name = stem_of(table.file) + (named ? "_" + column_stem(track.individual) : "");
    static const char* const kAxes[3] = {"_x", "_y", "_z"};
    for (const std::string& part : track.parts) {
      for (int k = 0; k < table.dims; ++k) s.columns.push_back(column_stem(part) + kAxes[k]);
    }
    s.values = track.coordinates;
    s.image_coordinates = table.dims == 2;
    for (long t = 0; t < s.values.rows(); ++t) {
      for (size_t j = 0; j < track.parts.size(); ++j) {
        auto point = s.values.row(t).segment(table.dims * static_cast<long>(j), table.dims);
        const double c = track.confidence(t, static_cast<long>(j));
        // NaN confidence of a scored part is no confidence: missing whenever a threshold applies.
        const bool unsure = track.scored[j] && threshold > 0 && !(c >= threshold);
        if (unsure || !point.allFinite()) point.setConstant(kNaN);
      }
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) {
    throw InputError(table.file + ": --individual: no individual named '" + shown_cell(options.individual) + "' (the file has " + names + ")");
  }
  return out;
}

bool looks_like_deeplabcut_csv(const std::string& text) {
  int row = 0;
  for (const TextLine& line : split_text_lines(text)) {
    if (trim_view(line.text).empty()) continue;
    const std::string cell = split_csv_cells(line.text).front();
    if (row == 0 && cell != "scorer") return false;
    if (row == 1) return cell == "bodyparts" || cell == "individuals";
    ++row;
  }
  return false;
}

bool looks_like_anipose_csv(const std::string& text) {
  std::vector<std::string> header;
  for (const TextLine& line : split_text_lines(text)) {
    if (trim_view(line.text).empty()) continue;
    header = split_csv_cells(line.text);
    break;
  }
  std::map<std::string, int> has;
  for (const std::string& name : header) has[name] = 1;
  if (!has.count("fnum")) return false;
  for (const std::string& name : header) {
    if (name.size() < 3 || name.compare(name.size() - 2, 2, "_x") != 0) continue;
    const std::string p = name.substr(0, name.size() - 2);
    if (has.count(p + "_y") && has.count(p + "_z") && (has.count(p + "_score") || has.count(p + "_error"))) return true;
  }
  return false;
}

std::vector<Sequence> parse_deeplabcut_csv(const std::string& text, const std::string& file, const KeypointOptions& options) {
  const std::vector<TextLine> lines = csv_lines(text, file);
  // The header rows: scorer, [individuals,] bodyparts, coords (pandas' column MultiIndex).
  std::vector<std::vector<std::string>> header;
  long header_line[4] = {0, 0, 0, 0};
  static const char* const kRows[] = {"scorer", "individuals", "bodyparts", "coords"};
  size_t next = 0;
  for (int level = 0; level < 4; ++level) {
    if (level == 1 && (next >= lines.size() || split_csv_cells(lines[next].text).front() != "individuals")) {
      header.emplace_back();  // single-animal: no individuals row
      continue;
    }
    if (next >= lines.size()) {
      throw InputError(file + ": DeepLabCut header: expected the row '" + kRows[level] + "', found the end of the file");
    }
    std::vector<std::string> cells = split_csv_cells(lines[next].text);
    if (cells.front() != kRows[level]) {
      throw InputError(located(file, lines[next].number, std::string("DeepLabCut header: expected the row '") + kRows[level] +
                                                         (level == 2 && header[1].empty() ? "' (or 'individuals')" : "'") +
                                                         ", found '" + shown_cell(cells.front()) + "'"));
    }
    if (!header.empty() && !header.front().empty() && cells.size() != header.front().size()) {
      throw InputError(located(file, lines[next].number, "DeepLabCut header: the row '" + std::string(kRows[level]) + "' has " +
                                                         std::to_string(cells.size()) + " cells, the row 'scorer' " +
                                                         std::to_string(header.front().size())));
    }
    header.push_back(std::move(cells));
    header_line[level] = lines[next].number;
    ++next;
  }
  const std::vector<std::string>& coords = header[3];
  const size_t width = coords.size();
  // Index columns: the first, and the empty ones after it (labelled data's folder/video/image).
  size_t first_value = 1;
  while (first_value < width && coords[first_value].empty()) ++first_value;
  std::vector<DeepLabCutColumn> columns;
  for (size_t c = first_value; c < width; ++c) columns.push_back({header[1].empty() ? "" : header[1][c], header[2][c], coords[c]});
  const auto place = [&](size_t column, int level) {
    return located(file, header_line[level], "DeepLabCut header: column " + std::to_string(column + first_value + 1));
  };
  std::vector<std::string> labels;
  std::vector<PartColumns> parts = deeplabcut_parts(columns, place, &labels);
  const int dims = check_parts(parts, file);
  std::vector<std::vector<double>> rows;
  for (size_t i = next; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split_csv_cells(lines[i].text);
    if (cells.size() != width) {
      throw InputError(located(file, lines[i].number, "expected " + std::to_string(width) + " values (as in the header rows), found " +
                                                          std::to_string(cells.size())));
    }
    std::vector<double> row(columns.size());
    for (size_t c = 0; c < columns.size(); ++c) row[c] = cell_value(cells[c + first_value], file, lines[i].number, labels[c]);
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(file + ": no data rows after the DeepLabCut header rows");
  const long frames = static_cast<long>(rows.size());
  return keypoint_sequences(
      table_of(parts, dims, as_matrix(rows, columns.size()), consecutive(frames), frames, KeypointFormat::kDeepLabCut, file), options);
}

std::vector<Sequence> deeplabcut_sequences(const std::vector<DeepLabCutColumn>& columns, const RowMatrix& values, const std::string& file,
                                           const ColumnPlace& place, const KeypointOptions& options) {
  std::vector<PartColumns> parts = deeplabcut_parts(columns, place, nullptr);
  const int dims = check_parts(parts, file);
  if (values.rows() == 0) throw InputError(file + ": the DeepLabCut table has no rows");
  return keypoint_sequences(table_of(parts, dims, values, consecutive(values.rows()), values.rows(), KeypointFormat::kDeepLabCut, file),
                            options);
}

std::vector<Sequence> parse_anipose_csv(const std::string& text, const std::string& file, const KeypointOptions& options) {
  const std::vector<TextLine> lines = csv_lines(text, file);
  if (lines.empty()) throw InputError(file + ": empty file, expected anipose's header row");
  const std::vector<std::string> header = split_csv_cells(lines[0].text);
  const long header_line = lines[0].number;
  std::map<std::string, long> column;
  for (size_t c = 0; c < header.size(); ++c) {
    if (!column.emplace(header[c], static_cast<long>(c)).second) {
      throw InputError(located(file, header_line, "anipose header: column '" + shown_cell(header[c]) + "' appears twice"));
    }
  }
  const auto find = [&](const std::string& name) {
    const auto it = column.find(name);
    return it == column.end() ? -1L : it->second;
  };
  const long fnum = find("fnum");
  if (fnum < 0) throw InputError(located(file, header_line, "anipose header: no column 'fnum'"));
  std::vector<PartColumns> parts;
  for (const std::string& name : header) {
    if (name.size() < 3 || name.compare(name.size() - 2, 2, "_x") != 0) continue;
    PartColumns p;
    p.part = name.substr(0, name.size() - 2);
    p.axis[0] = find(name);
    p.axis[1] = find(p.part + "_y");
    p.axis[2] = find(p.part + "_z");
    if (p.axis[1] < 0 && p.axis[2] < 0) continue;  // another column that ends in _x
    p.score = find(p.part + "_score");
    parts.push_back(p);
  }
  if (parts.empty()) throw InputError(located(file, header_line, "anipose header: no body part columns <part>_x,<part>_y,<part>_z"));
  for (const PartColumns& p : parts) {
    if (p.axis[1] < 0 || p.axis[2] < 0) {
      throw InputError(located(file, header_line, "anipose header: " + where(p) + " has no " + (p.axis[1] < 0 ? "y" : "z") + " column"));
    }
  }
  std::vector<std::vector<double>> rows;
  std::vector<long> frame_of_row;
  long first_frame = 0, last_frame = -1;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> cells = split_csv_cells(lines[i].text);
    if (cells.size() != header.size()) {
      throw InputError(located(file, lines[i].number, "expected " + std::to_string(header.size()) + " values (as in the header), found " +
                                                          std::to_string(cells.size())));
    }
    std::vector<double> row(header.size());
    for (size_t c = 0; c < header.size(); ++c) row[c] = cell_value(cells[c], file, lines[i].number, "'" + shown_cell(header[c]) + "'");
    const double f = row[fnum];
    if (!(f == std::floor(f)) || f < 0 || f > kMaxFrames) {
      throw InputError(located(file, lines[i].number, "column 'fnum': expected a frame number in 0.." + std::to_string(kMaxFrames) +
                                                          ", found '" + shown_cell(cells[fnum]) + "'"));
    }
    const long frame = static_cast<long>(f);
    if (rows.empty()) first_frame = frame;
    if (!rows.empty() && frame != last_frame + 1) {
      throw InputError(located(file, lines[i].number, "column 'fnum': expected frame " + std::to_string(last_frame + 1) + " after frame " +
                                                          std::to_string(last_frame) + ", found " + std::to_string(frame) +
                                                          " (anipose writes every frame, one row each)"));
    }
    last_frame = frame;
    frame_of_row.push_back(frame - first_frame);
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(file + ": no data rows after the header");
  return keypoint_sequences(
      table_of(parts, 3, as_matrix(rows, header.size()), frame_of_row, last_frame - first_frame + 1, KeypointFormat::kAnipose, file),
      options);
}

}  // namespace switchdyn
