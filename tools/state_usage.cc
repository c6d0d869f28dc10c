#include "tools/state_usage.h"

#include <cstdio>

namespace switchdyn {

void print_state_summary(const std::vector<StateSummary>& summary, double frame_rate) {
  std::printf("%-6s %8s %14s %14s %10s %7s\n", "state", "share", "mean duration", "median frames", "median s", "visits");
  for (const StateSummary& s : summary) {
    if (s.visits == 0) {
      std::printf("%-6d %8.3f %14s %14s %10s %7d\n", s.state, s.share, "-", "-", "-", s.visits);
    } else if (frame_rate > 0) {
      std::printf("%-6d %8.3f %14.1f %14.1f %10.3f %7d\n", s.state, s.share, s.mean_duration, s.median_duration,
                  s.median_duration / frame_rate, s.visits);
    } else {
      std::printf("%-6d %8.3f %14.1f %14.1f %10s %7d\n", s.state, s.share, s.mean_duration, s.median_duration, "-", s.visits);
    }
  }
  for (const StateSummary& s : summary) {
    if (s.visits == 0) std::printf("state %d: no frames\n", s.state);
  }
}

void print_state_usage(const std::vector<VariationalParams>& posteriors, int num_states, double frame_rate) {
  std::vector<std::vector<Segment>> segments;
  for (const VariationalParams& q : posteriors) segments.push_back(segments_from_states(most_likely_states(q.state_prob), q.state_prob));
  print_state_summary(summarize_segments(segments, num_states), frame_rate);
}

}  // namespace switchdyn
