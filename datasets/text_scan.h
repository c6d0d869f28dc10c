#pragma once
// Shared helpers for the text readers (BVH, ASF/AMC): whole-file reading, a line splitter that
// accepts LF, CRLF and bare CR in one file, whitespace tokenising and strtod-based number parsing
// over the file buffer (no iostream per number: a 5,000-frame file must parse in milliseconds).
// Internal to datasets/; depends only on the standard library.

#include <string>
#include <string_view>
#include <vector>

namespace switchdyn {

// Reads a file's bytes; InputError when it is missing, a folder or unreadable.
std::string read_file_bytes(const std::string& path);

// One line of a text file: its 1-based number and its text without the line ending.
struct TextLine {
  long number = 0;
  std::string_view text;
};

// Splits text into lines (LF, CRLF or bare CR, mixed freely). The views point into `text`.
std::vector<TextLine> split_text_lines(std::string_view text);

// Whitespace-separated (space, tab, vertical tab, form feed) words of a line.
std::vector<std::string_view> split_words(std::string_view line);

std::string_view trim_view(std::string_view s);

// Parses one finite number that spans the whole word; false when it does not.
// The word must point into a NUL-terminated buffer whose next byte after the word is a
// delimiter or the NUL (true for words split out of a std::string).
bool parse_number(std::string_view word, double* value);

// Parses a number or throws InputError "file:line: expected <what>, found '<word>'".
double expect_number(std::string_view word, const std::string& file, long line, const std::string& what);

// The cells of one CSV line: a cell in double quotes may hold commas ("" is a quote, as pandas
// writes a name with a comma in it); carriage returns outside quotes are dropped and every
// cell is trimmed of whitespace.
std::vector<std::string> split_csv_cells(std::string_view line);

// A cell as it may be shown in a message: control and non-ASCII bytes as \xNN, at most 40 bytes.
std::string shown_cell(std::string_view text);

// Lower-cases ASCII.
std::string lower_ascii(std::string_view s);

}  // namespace switchdyn
