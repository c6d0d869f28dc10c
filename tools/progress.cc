#include "tools/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace switchdyn {
namespace {

std::string duration(double seconds) {
  char text[32];
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  if (seconds < 60) std::snprintf(text, sizeof text, "%.1f s", seconds);
  else if (seconds < 3600) std::snprintf(text, sizeof text, "%dm%02ds", static_cast<int>(seconds) / 60, static_cast<int>(seconds) % 60);
  else std::snprintf(text, sizeof text, "%dh%02dm", static_cast<int>(seconds) / 3600, (static_cast<int>(seconds) / 60) % 60);
  return text;
}

}  // namespace

double estimate_seconds_left(int round, int max_rounds, double seconds) {
  if (max_rounds <= 0 || round <= 0) return NAN;
  return seconds / round * std::max(0, max_rounds - round);
}

std::string ProgressPrinter::format_line(const std::string& label, int round, int max_rounds, double elbo_per_entry,
                                         double seconds, double seconds_left) {
  char text[256];
  const std::string of = max_rounds > 0 ? "/" + std::to_string(max_rounds) : "";
  const std::string left = std::isfinite(seconds_left) ? "  ~" + duration(seconds_left) + " left at most" : "";
  std::snprintf(text, sizeof text, "%s: round %d%s  ELBO/entry %.5f  elapsed %s%s", label.c_str(), round, of.c_str(),
                elbo_per_entry, duration(seconds).c_str(), left.c_str());
  return text;
}

ProgressPrinter::ProgressPrinter(ProgressOptions options) : options_(std::move(options)) {
  terminal_ = options_.terminal >= 0 ? options_.terminal == 1 : ::isatty(::fileno(options_.stream)) == 1;
}

ProgressPrinter::~ProgressPrinter() { finish(); }

void ProgressPrinter::update(int round, const ElboTerms& terms, double seconds) {
  if (options_.quiet || finished_) return;
  last_round_ = round;
  last_elbo_ = terms.elbo_per_entry();
  last_seconds_ = seconds;
  const std::string line = format_line(options_.label, round, options_.max_rounds, last_elbo_, seconds,
                                       estimate_seconds_left(round, options_.max_rounds, seconds));
  if (terminal_) {
    // Carriage return and padding over the previous, possibly longer, line.
    std::fprintf(options_.stream, "\r%s%*s", line.c_str(), static_cast<int>(last_width_ > line.size() ? last_width_ - line.size() : 0), "");
    std::fflush(options_.stream);
    last_width_ = line.size();
    open_line_ = true;
    return;
  }
  last_printed_ = false;
  if (seconds - last_print_ >= options_.log_interval_s || round == options_.max_rounds) {
    std::fprintf(options_.stream, "%s\n", line.c_str());
    std::fflush(options_.stream);
    last_print_ = seconds;
    last_printed_ = true;
  }
}

void ProgressPrinter::finish(const std::string& note) {
  if (finished_) return;
  finished_ = true;
  if (options_.quiet) return;
  if (terminal_) {
    if (open_line_) std::fprintf(options_.stream, "%s\n", note.empty() ? "" : ("  " + note).c_str());
  } else if ((!last_printed_ && last_round_ > 0) || !note.empty()) {
    if (last_round_ > 0 && !last_printed_) {
      std::fprintf(options_.stream, "%s\n",
                   format_line(options_.label, last_round_, options_.max_rounds, last_elbo_, last_seconds_, NAN).c_str());
    }
    if (!note.empty()) std::fprintf(options_.stream, "%s: %s\n", options_.label.c_str(), note.c_str());
  }
  std::fflush(options_.stream);
}

std::function<void(int, const ElboTerms&, double)> make_fit_progress(int max_rounds, bool quiet, const std::string& label) {
  ProgressOptions options;
  options.label = label;
  options.max_rounds = max_rounds;
  options.quiet = quiet;
  auto printer = std::make_shared<ProgressPrinter>(options);
  return [printer](int round, const ElboTerms& terms, double seconds) { printer->update(round, terms, seconds); };
}

}  // namespace switchdyn
