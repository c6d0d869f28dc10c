// Fits shared over ranks (solvers/runtime/distributed.h), without MPI: a process group whose
// ranks are threads of this process, so that the sharing of the rounds is tested in every
// build. Three ranks fit the model one process fits, bit for bit, whatever the thread count of
// each; and the assignment of work to ranks is balanced and the same on every rank.

#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "datasets/switching_oscillator.h"
#include "solvers/runtime/distributed.h"
#include "solvers/train/fit.h"

namespace switchdyn {
namespace {

// What the ranks share: a barrier and each rank's buffer of the collective in progress.
class ThreadWorld {
 public:
  explicit ThreadWorld(int size) : size_(size), buffers_(size), flags_(size) {}
  int size() const { return size_; }

  void gather(int rank, std::vector<double>* values, const std::vector<long>& counts) {
    buffers_[rank] = values;
    wait();
    long at = 0;
    for (int r = 0; r < size_; ++r) {
      if (r != rank) std::copy(buffers_[r]->begin() + at, buffers_[r]->begin() + at + counts[r], values->begin() + at);
      at += counts[r];
    }
    wait();  // nobody writes its buffer again before every rank has read it
  }
  bool any(int rank, bool flag) {
    flags_[rank] = flag;
    wait();
    bool out = false;
    for (bool f : flags_) out = out || f;
    wait();
    return out;
  }

 private:
  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    const long generation = generation_;
    if (++arrived_ == size_) {
      arrived_ = 0;
      ++generation_;
      ready_.notify_all();
    } else {
      ready_.wait(lock, [&] { return generation_ != generation; });
    }
  }

  int size_;
  std::vector<std::vector<double>*> buffers_;
  std::vector<bool> flags_;
  std::mutex mutex_;
  std::condition_variable ready_;
  int arrived_ = 0;
  long generation_ = 0;
};

class ThreadRank : public ProcessGroup {
 public:
  ThreadRank(ThreadWorld* world, int rank) : world_(world), rank_(rank) {}
  int rank() const override { return rank_; }
  int size() const override { return world_->size(); }
  void gather(std::vector<double>* values, const std::vector<long>& counts) const override {
    world_->gather(rank_, values, counts);
  }
  bool any(bool flag) const override { return world_->any(rank_, flag); }

 private:
  ThreadWorld* world_;
  int rank_;
};

std::vector<Sequence> oscillators() {
  std::vector<Sequence> out;
  for (int n = 0; n < 5; ++n) {
    SwitchingOscillatorOptions o;
    o.num_frames = 90 + 37 * n;  // unequal, so that the ranks' shares differ
    o.seed = 10 + n;
    Sequence s = simulate_switching_oscillator(o).sequence;
    s.name = "seq" + std::to_string(n);
    out.push_back(std::move(s));
  }
  return out;
}

void expect_same_model(const GenerativeParams& a, const GenerativeParams& b) {
  EXPECT_EQ(a.emission, b.emission);
  EXPECT_EQ(a.transition, b.transition);
  EXPECT_EQ(a.switch_weights, b.switch_weights);
  EXPECT_EQ(a.switch_bias, b.switch_bias);
  EXPECT_EQ(a.initial_state_logits, b.initial_state_logits);
  EXPECT_EQ(a.initial_latent, b.initial_latent);
  EXPECT_EQ(a.obs_sd, b.obs_sd);
}

// The fit of `data` on one process and on three ranks (threads): the same model and posteriors.
void expect_ranks_fit_the_one_process_model(const std::vector<Sequence>& data, int max_rounds) {
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 2;
  FitOptions options;
  options.seed = 3;
  options.max_rounds = options.min_rounds = max_rounds;
  options.prefit_rounds = 3;
  options.transition_frames = 64;  // fewer than half the frames: the sampled transition solves
  const FitResult one = fit_model(data, config, options);

  constexpr int kRanks = 3;
  ThreadWorld world(kRanks);
  std::vector<FitResult> results(kRanks);
  std::vector<std::thread> ranks;
  for (int r = 0; r < kRanks; ++r) {
    ranks.emplace_back([&, r] {
      ThreadRank group(&world, r);
      FitOptions o = options;
      o.processes = &group;
      o.num_threads = 2;  // each sub-problem is solved on one thread: the count changes no result
      results[r] = fit_model(data, config, o);
    });
  }
  for (std::thread& t : ranks) t.join();
  for (int r = 0; r < kRanks; ++r) {
    SCOPED_TRACE("rank " + std::to_string(r));
    expect_same_model(one.model.params, results[r].model.params);
    EXPECT_EQ(one.report.rounds, results[r].report.rounds);
    ASSERT_EQ(one.posteriors.size(), results[r].posteriors.size());
    for (size_t n = 0; n < one.posteriors.size(); ++n) {
      EXPECT_TRUE(one.posteriors[n].mean == results[r].posteriors[n].mean) << "sequence " << n;
      EXPECT_TRUE(one.posteriors[n].state_prob == results[r].posteriors[n].state_prob) << "sequence " << n;
    }
  }
}

// A sequence longer than a variational chunk (4,096 frames) among short ones: its chunks are
// solved by the rank that owns the sequence, and their trust radii travel with its posterior.
TEST(DistributedFit, ARecordingSolvedInChunksIsSharedLikeTheOthers) {
  std::vector<Sequence> data = oscillators();
  SwitchingOscillatorOptions o;
  o.num_frames = 9000;
  o.seed = 42;
  Sequence long_one = simulate_switching_oscillator(o).sequence;
  long_one.name = "long";
  data.insert(data.begin() + 1, std::move(long_one));
  expect_ranks_fit_the_one_process_model(data, 3);
}

TEST(DistributedFit, ThreeRanksFitTheOneProcessModelBitForBit) { expect_ranks_fit_the_one_process_model(oscillators(), 8); }

TEST(DistributedFit, RanksGivenOtherDataRefuseToStart) {
  std::vector<Sequence> data = oscillators();
  ModelConfig config;
  config.num_states = 2;
  config.latent_dim = 2;
  ThreadWorld world(2);
  std::vector<std::string> errors(2);
  std::vector<std::thread> ranks;
  for (int r = 0; r < 2; ++r) {
    ranks.emplace_back([&, r] {
      ThreadRank group(&world, r);
      std::vector<Sequence> mine = data;
      if (r == 1) mine[2].values(5, 1) += 1e-9;
      FitOptions o;
      o.processes = &group;
      try {
        fit_model(mine, config, o);
      } catch (const std::exception& e) {
        errors[r] = e.what();
      }
    });
  }
  for (std::thread& t : ranks) t.join();
  for (const std::string& e : errors) EXPECT_NE(e.find("rank 1 of 2 has other data or options than rank 0"), std::string::npos) << e;
}

TEST(AssignToRanks, BalancesCostAndIsDeterministic) {
  const std::vector<long> costs = {50, 400, 120, 300, 80, 260};
  const std::vector<int> owner = assign_to_ranks(costs, 3);
  EXPECT_EQ(owner, assign_to_ranks(costs, 3));
  std::vector<long> load(3, 0);
  for (size_t i = 0; i < costs.size(); ++i) load[owner[i]] += costs[i];
  EXPECT_EQ(owner[1], 0) << "the costliest first, to rank 0";
  EXPECT_LE(*std::max_element(load.begin(), load.end()) - *std::min_element(load.begin(), load.end()), 150);
  EXPECT_EQ(assign_to_ranks(costs, 1), std::vector<int>(costs.size(), 0));
  // More ranks than work: the extra ranks get none.
  EXPECT_EQ(assign_to_ranks({5, 7}, 4), (std::vector<int>{1, 0}));
}

}  // namespace
}  // namespace switchdyn
