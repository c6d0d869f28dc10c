#pragma once
// Progress of long work (fit, infer, experiment): on a terminal one line rewritten in place
// ("round 12/150  ELBO/entry -1.2345  3.2 s  ~ 36 s left"), elsewhere plain log lines (at most
// about one a second, and the last), nothing at all when quiet.

#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "solvers/variational/elbo.h"

namespace switchdyn {

struct ProgressOptions {
  std::string label = "fit";      // what the line names ("fit", "infer", "experiment 3/10")
  int max_rounds = 0;             // 0: unknown (no estimate of the time left)
  bool quiet = false;
  int terminal = -1;              // 1 / 0 forces terminal / log mode; -1: isatty(stream)
  double log_interval_s = 1.0;    // log mode: seconds between lines
  std::FILE* stream = stderr;
};

class ProgressPrinter {
 public:
  explicit ProgressPrinter(ProgressOptions options);
  ~ProgressPrinter();  // ends the terminal line
  ProgressPrinter(const ProgressPrinter&) = delete;
  ProgressPrinter& operator=(const ProgressPrinter&) = delete;

  // After each round: seconds since the work started (as FitOptions::on_round gives it).
  void update(int round, const ElboTerms& terms, double seconds);
  // A final line (or the end of the rewritten one), once; `note` e.g. "converged".
  void finish(const std::string& note = "");

  bool terminal() const { return terminal_; }
  // The text of one progress line (no line ending), for the tests and for other printers.
  static std::string format_line(const std::string& label, int round, int max_rounds, double elbo_per_entry,
                                 double seconds, double seconds_left);

 private:
  ProgressOptions options_;
  bool terminal_ = false;
  bool open_line_ = false;    // a terminal line awaits its line ending
  bool finished_ = false;
  double last_print_ = -1e300;
  size_t last_width_ = 0;
  int last_round_ = 0;
  double last_elbo_ = 0.0, last_seconds_ = 0.0;
  bool last_printed_ = true;
};

// Estimate of the seconds left: the mean time per round so far times the rounds left. An upper
// bound when a convergence rule can stop the work early.
double estimate_seconds_left(int round, int max_rounds, double seconds);

// A FitOptions::on_round callback printing progress; the printer lives as long as the
// callback (its last copy ends the terminal line).
std::function<void(int round, const ElboTerms& terms, double seconds)> make_fit_progress(int max_rounds, bool quiet,
                                                                                         const std::string& label = "fit");

}  // namespace switchdyn
