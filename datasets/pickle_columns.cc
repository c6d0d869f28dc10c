#include "datasets/pickle_columns.h"

#include <cstdlib>
#include <map>
#include <memory>

#include "datasets/errors.h"

namespace switchdyn {
namespace {

// Values held, copied into the memo and out again; the budget bounds what a small pickle can
// make by copying a list into itself again and again.
constexpr long kMaxNodes = 1000000;

struct Value {
  enum class Kind { kMark, kNone, kNumber, kString, kList, kTuple, kDict };
  Kind kind = Kind::kNone;
  std::string text;
  std::vector<Value> items;
};

long count_nodes(const Value& v) {
  long n = 1;
  for (const Value& item : v.items) n += count_nodes(item);
  return n;
}

class Reader {
 public:
  Reader(const std::string& bytes, const std::string& what) : bytes_(bytes), what_(what) {}

  Value run() {
    if (!bytes_.empty() && static_cast<unsigned char>(bytes_[0]) == 0x80) {
      const int protocol = bytes_.size() > 1 ? static_cast<unsigned char>(bytes_[1]) : -1;
      fail(0, "pickled with protocol " + std::to_string(protocol) + "; this reader takes protocol 0 (what PyTables writes)");
    }
    while (at_ < bytes_.size()) {
      const size_t start = at_;
      const char op = bytes_[at_++];
      switch (op) {
        case '(': push({Value::Kind::kMark, "", {}}); break;
        case 'N': push({Value::Kind::kNone, "", {}}); break;
        case 'I':
        case 'L':
        case 'F': push({Value::Kind::kNumber, line(start), {}}); break;
        case 'V': push({Value::Kind::kString, unicode(line(start)), {}}); break;
        case 'S': push({Value::Kind::kString, quoted(line(start), start), {}}); break;
        case ']': push({Value::Kind::kList, "", {}}); break;
        case ')': push({Value::Kind::kTuple, "", {}}); break;
        case '}': push({Value::Kind::kDict, "", {}}); break;
        case 'l': push({Value::Kind::kList, "", since_mark(start)}); break;
        case 't': push({Value::Kind::kTuple, "", since_mark(start)}); break;
        case 'd': push({Value::Kind::kDict, "", since_mark(start)}); break;
        case 'a': append(1, start); break;
        case 's': append(2, start); break;
        case 'e':
        case 'u': {
          std::vector<Value> items = since_mark(start);
          Value& target = top(start);
          for (Value& item : items) target.items.push_back(std::move(item));
          break;
        }
        case 'p': memo_[index(line(start), start)] = top(start); spend(top(start), start); break;
        case 'g': {
          const auto it = memo_.find(index(line(start), start));
          if (it == memo_.end()) fail(start, "GET of a memo entry never PUT");
          spend(it->second, start);
          push(it->second);
          break;
        }
        case '.':
          if (stack_.size() != 1 || stack_[0].kind == Value::Kind::kMark) fail(start, "STOP with " + std::to_string(stack_.size()) + " values on the stack");
          return stack_[0];
        default: fail(start, "opcode '" + printable(op) + "' is not one of a list of string tuples");
      }
    }
    fail(at_, "no STOP opcode: the pickle is truncated");
  }

 private:
  [[noreturn]] void fail(size_t offset, const std::string& message) const {
    throw InputError(what_ + ": byte " + std::to_string(offset) + ": " + message);
  }

  static std::string printable(char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) return std::string(1, c);
    static const char* const kHex = "0123456789abcdef";
    return std::string("\\x") + kHex[u >> 4] + kHex[u & 15];
  }

  std::string line(size_t start) {
    const size_t end = bytes_.find('\n', at_);
    if (end == std::string::npos) fail(start, "argument without its line end: the pickle is truncated");
    std::string text = bytes_.substr(at_, end - at_);
    at_ = end + 1;
    return text;
  }

  // raw-unicode-escape: bytes are Latin-1 code points, \uXXXX and \UXXXXXXXX others; as UTF-8.
  std::string unicode(const std::string& raw) const {
    std::string out;
    for (size_t i = 0; i < raw.size(); ++i) {
      unsigned long code = static_cast<unsigned char>(raw[i]);
      if (raw[i] == '\\' && i + 1 < raw.size() && (raw[i + 1] == 'u' || raw[i + 1] == 'U')) {
        const size_t digits = raw[i + 1] == 'u' ? 4 : 8;
        const std::string hex = raw.substr(i + 2, digits);
        if (hex.size() == digits && hex.find_first_not_of("0123456789abcdefABCDEF") == std::string::npos) {
          code = std::strtoul(hex.c_str(), nullptr, 16);
          i += 1 + digits;
        }
      }
      if (code > 0x10ffff) code = 0xfffd;
      if (code < 0x80) {
        out.push_back(static_cast<char>(code));
      } else if (code < 0x800) {
        out.push_back(static_cast<char>(0xc0 | (code >> 6)));
        out.push_back(static_cast<char>(0x80 | (code & 0x3f)));
      } else if (code < 0x10000) {
        out.push_back(static_cast<char>(0xe0 | (code >> 12)));
        out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3f)));
        out.push_back(static_cast<char>(0x80 | (code & 0x3f)));
      } else {
        out.push_back(static_cast<char>(0xf0 | (code >> 18)));
        out.push_back(static_cast<char>(0x80 | ((code >> 12) & 0x3f)));
        out.push_back(static_cast<char>(0x80 | ((code >> 6) & 0x3f)));
        out.push_back(static_cast<char>(0x80 | (code & 0x3f)));
      }
    }
    return out;
  }

  // STRING's argument: a Python repr in quotes; its escapes are kept as written except \\ and \'.
  std::string quoted(const std::string& raw, size_t start) const {
    if (raw.size() < 2 || (raw.front() != '\'' && raw.front() != '"') || raw.back() != raw.front()) {
      fail(start, "STRING argument is not quoted");
    }
    std::string out;
    for (size_t i = 1; i + 1 < raw.size(); ++i) {
      if (raw[i] == '\\' && i + 2 < raw.size() && (raw[i + 1] == '\\' || raw[i + 1] == '\'' || raw[i + 1] == '"')) ++i;
      out.push_back(raw[i]);
    }
    return out;
  }

  long index(const std::string& text, size_t start) const {
    char* end = nullptr;
    const long n = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || n < 0 || n > kMaxNodes) fail(start, "memo index '" + text + "' is not a small whole number");
    return n;
  }

  void spend(const Value& v, size_t start) {
    nodes_ += count_nodes(v);
    if (nodes_ > kMaxNodes) fail(start, "more than " + std::to_string(kMaxNodes) + " values: not a list of column names");
  }

  void push(Value v) {
    ++nodes_;
    stack_.push_back(std::move(v));
  }

  Value& top(size_t start) {
    if (stack_.empty() || stack_.back().kind == Value::Kind::kMark) fail(start, "opcode needs a value on the stack, found none");
    return stack_.back();
  }

  std::vector<Value> since_mark(size_t start) {
    size_t mark = stack_.size();
    while (mark > 0 && stack_[mark - 1].kind != Value::Kind::kMark) --mark;
    if (mark == 0) fail(start, "no MARK before the opcode");
    std::vector<Value> items(std::make_move_iterator(stack_.begin() + static_cast<long>(mark)), std::make_move_iterator(stack_.end()));
    stack_.resize(mark - 1);
    return items;
  }

  // APPEND (1 value onto a list) or SETITEM (key and value into a dict).
  void append(size_t count, size_t start) {
    if (stack_.size() < count + 1) fail(start, "opcode needs " + std::to_string(count + 1) + " values on the stack");
    Value& target = stack_[stack_.size() - count - 1];
    const Value::Kind want = count == 1 ? Value::Kind::kList : Value::Kind::kDict;
    if (target.kind != want) fail(start, count == 1 ? "APPEND to something not a list" : "SETITEM on something not a dict");
    for (size_t k = stack_.size() - count; k < stack_.size(); ++k) {
      if (stack_[k].kind == Value::Kind::kMark) fail(start, "a MARK where a value was expected");
      target.items.push_back(std::move(stack_[k]));
    }
    stack_.resize(stack_.size() - count);
  }

  const std::string& bytes_;
  const std::string& what_;
  size_t at_ = 0;
  long nodes_ = 0;
  std::vector<Value> stack_;
  std::map<long, Value> memo_;
};

}  // namespace

std::vector<std::vector<std::string>> parse_pickled_column_tuples(const std::string& bytes, const std::string& what) {
  const Value root = Reader(bytes, what).run();
  if (root.kind != Value::Kind::kList) throw InputError(what + ": expected a pickled list of column tuples, found another object");
  std::vector<std::vector<std::string>> columns;
  for (size_t c = 0; c < root.items.size(); ++c) {
    const Value& item = root.items[c];
    if (item.kind != Value::Kind::kTuple) {
      throw InputError(what + ": column " + std::to_string(c + 1) + " is not a tuple of names (a column MultiIndex)");
    }
    std::vector<std::string> names;
    for (const Value& name : item.items) {
      if (name.kind != Value::Kind::kString) throw InputError(what + ": column " + std::to_string(c + 1) + " has a name that is not a string");
      names.push_back(name.text);
    }
    columns.push_back(std::move(names));
  }
  return columns;
}

}  // namespace switchdyn
