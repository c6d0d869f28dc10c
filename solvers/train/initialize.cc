#include "solvers/train/initialize.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "ceres_model/transition.h"
#include "datasets/errors.h"
#include "solvers/evaluate/gap_filling.h"
#include "solvers/model/normalization.h"

namespace switchdyn {
namespace {

constexpr double kProjectionRidge = 1e-6;

// Top-K principal directions of the observed data, scaled so latents have unit variance.
void fit_pca(const std::vector<const RowMatrix*>& data, const InitializationOptions& options, std::mt19937_64* rng,
             GenerativeParams* params) {
  const int d = params->num_channels, k = params->config.latent_dim;
  long total = 0;
  for (const RowMatrix* x : data) total += x->rows();
  RowMatrix stacked(total, d);
  RowMatrix observed(total, d);
  long row = 0;
  for (const RowMatrix* x : data) {
    stacked.middleRows(row, x->rows()) = *x;
    row += x->rows();
  }
  observed = stacked.unaryExpr([](double v) { return std::isnan(v) ? 0.0 : 1.0; });
  const bool has_missing = observed.minCoeff() < 1.0;
  stacked = stacked.unaryExpr([](double v) { return std::isnan(v) ? 0.0 : v; });
  RowMatrix filled = stacked;

  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd w(d, k);
  Eigen::VectorXd b(d);
  const int sweeps = has_missing ? options.pca_iterations : 1;
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    b = filled.colwise().mean().transpose();
    const RowMatrix centred = filled.rowwise() - b.transpose();
    const Eigen::MatrixXd cov = (centred.transpose() * centred) / static_cast<double>(std::max<long>(total - 1, 1));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
    for (int c = 0; c < k; ++c) {
      if (c < d) {
        const double lambda = std::max(eig.eigenvalues()(d - 1 - c), 1e-6);
        w.col(c) = eig.eigenvectors().col(d - 1 - c) * std::sqrt(lambda);
      } else {  // more latent dimensions than channels: small random directions
        for (int r = 0; r < d; ++r) w(r, c) = 1e-2 * normal(*rng);
      }
    }
    if (!has_missing) break;
    // EM step: impute missing entries from the current low-rank reconstruction.
    params->set_emission(w, b);
    long offset = 0;
    for (const RowMatrix* x : data) {
      const VariationalParams q = project_onto_emission(*params, *x);
      const RowMatrix recon = (q.mean * w.transpose()).rowwise() + b.transpose();
      for (long t = 0; t < x->rows(); ++t) {
        for (int c = 0; c < d; ++c) {
          if (observed(offset + t, c) == 0.0) filled(offset + t, c) = recon(t, c);
        }
      }
      offset += x->rows();
    }
  }
  params->set_emission(w, b);
}

// The random baseline's emission: b the data's mean, W Gaussian with entries of the data's
// per-channel variance over K, so that W z has about the data's spread for unit latents.
void random_emission(const std::vector<const RowMatrix*>& data, std::mt19937_64* rng, GenerativeParams* params) {
  const int d = params->num_channels, k = params->config.latent_dim;
  const ChannelMoments moments = ChannelMoments::of(data);
  const Eigen::VectorXd b = moments.mean;
  const double variance = std::max(moments.variance().mean(), 1e-6);
  std::normal_distribution<double> normal(0.0, std::sqrt(variance / k));
  Eigen::MatrixXd w(d, k);
  for (int r = 0; r < d; ++r) {
    for (int c = 0; c < k; ++c) w(r, c) = normal(*rng);
  }
  params->set_emission(w, b);
}

double observation_sd(const GenerativeParams& params, const std::vector<const RowMatrix*>& data,
                      const std::vector<VariationalParams>& posteriors, double floor) {
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  double sum = 0.0;
  long count = 0;
  for (size_t n = 0; n < data.size(); ++n) {
    const RowMatrix recon = (posteriors[n].mean * w.transpose()).rowwise() + b.transpose();
    for (long t = 0; t < data[n]->rows(); ++t) {
      for (int c = 0; c < params.num_channels; ++c) {
        const double x = (*data[n])(t, c);
        if (std::isnan(x)) continue;
        sum += (x - recon(t, c)) * (x - recon(t, c));
        ++count;
      }
    }
  }
  return std::max(std::sqrt(sum / std::max<long>(count, 1)), floor);
}

// Hard k-means (k-means++ seeding, best of several restarts) on rows of features.
std::vector<int> kmeans(const RowMatrix& features, int clusters, const InitializationOptions& options,
                        std::mt19937_64* rng) {
  const long n = features.rows();
  std::vector<int> best(n, 0);
  double best_inertia = std::numeric_limits<double>::infinity();
  for (int restart = 0; restart < options.kmeans_restarts; ++restart) {
    RowMatrix centres(clusters, features.cols());
    std::uniform_int_distribution<long> pick(0, n - 1);
    centres.row(0) = features.row(pick(*rng));
    Eigen::VectorXd dist2 = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
    for (int c = 1; c < clusters; ++c) {
      for (long i = 0; i < n; ++i) dist2(i) = std::min(dist2(i), (features.row(i) - centres.row(c - 1)).squaredNorm());
      std::discrete_distribution<long> weighted(dist2.data(), dist2.data() + n);
      centres.row(c) = features.row(dist2.sum() > 0 ? weighted(*rng) : pick(*rng));
    }
    std::vector<int> label(n, 0);
    double inertia = 0.0;
    for (int iteration = 0; iteration < options.kmeans_iterations; ++iteration) {
      inertia = 0.0;
      bool moved = iteration == 0;
      for (long i = 0; i < n; ++i) {
        Eigen::Index nearest;
        inertia += (centres.rowwise() - features.row(i)).rowwise().squaredNorm().minCoeff(&nearest);
        moved = moved || label[i] != static_cast<int>(nearest);
        label[i] = static_cast<int>(nearest);
      }
      // No frame moved: the centres would come out as they went in, and every later iteration
      // would repeat this one.
      if (!moved) break;
      RowMatrix sums = RowMatrix::Zero(clusters, features.cols());
      Eigen::VectorXd counts = Eigen::VectorXd::Zero(clusters);
      for (long i = 0; i < n; ++i) {
        sums.row(label[i]) += features.row(i);
        counts(label[i]) += 1;
      }
      for (int c = 0; c < clusters; ++c) {
        if (counts(c) > 0) centres.row(c) = sums.row(c) / counts(c);
      }
    }
    if (inertia < best_inertia) {
      best_inertia = inertia;
      best = label;
    }
  }
  return best;
}

// Per-frame features that a first clustering into states can use, each in the geometry of the
// data (latents scaled by their emission column's norm: PCA's latents are whitened, so a raw
// latent would weigh a small motion, such as the pendulum's vertical bob, as much as its swing):
//  - increments z_t - z_{t-1}: the direction of motion (the pendulum's swing direction);
//  - speed and acceleration magnitudes, smoothed over a few frames: the rhythm, for regimes that
//    move alike but at different rates;
//  - positions z_t: postures.
std::vector<RowMatrix> candidate_state_features(const std::vector<VariationalParams>& latents,
                                                const Eigen::VectorXd& latent_scale) {
  long rows = 0;
  for (const auto& q : latents) rows += q.num_frames();
  const long k = latent_scale.size();
  RowMatrix increments(rows, k), rhythm(rows, 2), positions(rows, k);
  long r = 0;
  for (const auto& q : latents) {
    const RowMatrix z = q.mean.array().rowwise() * latent_scale.transpose().array();
    const int frames = q.num_frames();
    Eigen::VectorXd speed(frames), acceleration(frames);
    for (int t = 0; t < frames; ++t) {
      const int a = std::max(t - 1, 0), b = std::min(t + 1, frames - 1);
      speed(t) = (z.row(b) - z.row(a)).norm() / std::max(b - a, 1);
      acceleration(t) = (z.row(b) - 2 * z.row(t) + z.row(a)).norm();
    }
    constexpr int kSmooth = 3;
    for (int t = 0; t < frames; ++t) {
      const int a = std::max(t - kSmooth, 0), b = std::min(t + kSmooth, frames - 1);
      increments.row(r) = z.row(std::max(t, 1)) - z.row(std::max(t, 1) - 1);
      rhythm.row(r) << speed.segment(a, b - a + 1).mean(), acceleration.segment(a, b - a + 1).mean();
      positions.row(r) = z.row(t);
      ++r;
    }
  }
  return {increments, rhythm, positions};
}

void set_hard_states(const std::vector<int>& labels, int num_states, double confidence,
                     std::vector<VariationalParams>* posteriors) {
  long r = 0;
  for (auto& q : *posteriors) {
    q.state_prob = RowMatrix::Constant(q.num_frames(), num_states, (1.0 - confidence) / (num_states - 1));
    for (int t = 0; t < q.num_frames(); ++t) q.state_prob(t, labels[r++]) = confidence;
  }
}

// Weighted least squares z_t ~ sum_j L_j z_{t-lags[j]} + c for one state; returns the
// stacked coefficients [L_1 ... L_J c] (K x (J K + 1)) and the residual sd per dimension.
void fit_state_autoregression(const ModelConfig& config, const std::vector<VariationalParams>& posteriors, int state,
                              Eigen::MatrixXd* coefficients, Eigen::VectorXd* residual_sd) {
  const int k = config.latent_dim, lags = static_cast<int>(config.lags.size());
  const int p = lags * k + 1;
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(p, p), cross = Eigen::MatrixXd::Zero(p, k);
  Eigen::VectorXd features(p);
  double weight_sum = 0.0;
  for (const auto& q : posteriors) {
    for (int t = config.max_lag(); t < q.num_frames(); ++t) {
      for (int j = 0; j < lags; ++j) features.segment(j * k, k) = q.mean.row(t - config.lags[j]).transpose();
      features(p - 1) = 1.0;
      const double w = q.state_prob(t, state);
      gram += w * features * features.transpose();
      cross += w * features * q.mean.row(t);
      weight_sum += w;
    }
  }
  gram.diagonal().array() += 1e-6 * (gram.trace() / p + 1e-12);
  const Eigen::MatrixXd beta = gram.ldlt().solve(cross);  // p x K
  *coefficients = beta.transpose();
  Eigen::VectorXd sq = Eigen::VectorXd::Zero(k);
  for (const auto& q : posteriors) {
    for (int t = config.max_lag(); t < q.num_frames(); ++t) {
      for (int j = 0; j < lags; ++j) features.segment(j * k, k) = q.mean.row(t - config.lags[j]).transpose();
      features(p - 1) = 1.0;
      const Eigen::VectorXd residual = q.mean.row(t).transpose() - *coefficients * features;
      sq += q.state_prob(t, state) * residual.cwiseAbs2();
    }
  }
  constexpr double kMinTransitionSd = 1e-2;
  *residual_sd = (sq / std::max(weight_sum, 1e-12)).cwiseSqrt().cwiseMax(kMinTransitionSd);
}

// Hard-EM over per-state linear autoregressions ("k-means for dynamics"): refit each state's
// regression on its frames, give each frame to the state that predicts it best (the
// Gaussian negative log-likelihood summed over a short window, so single frames do not
// flicker), until no frame moves. k-means on increments separates motion by direction; this
// also separates regimes that move alike but at different speeds or rhythms.
// Returns the final negative log-likelihood of the frames under their states' regressions.
double refine_states_by_regression(const ModelConfig& config, const InitializationOptions& options,
                                   std::vector<VariationalParams>* posteriors) {
  const int s = config.num_states, k = config.latent_dim, lags = static_cast<int>(config.lags.size());
  if (s < 2) return 0.0;
  constexpr int kWindow = 2;  // frames on each side
  std::vector<Eigen::MatrixXd> coefficients(s);
  std::vector<Eigen::VectorXd> sds(s);
  double total_cost = std::numeric_limits<double>::infinity();
  for (int iteration = 0; iteration <= options.regression_iterations; ++iteration) {
    for (int state = 0; state < s; ++state) fit_state_autoregression(config, *posteriors, state, &coefficients[state], &sds[state]);
    bool moved = false;
    double cost_now = 0.0;
    std::vector<RowMatrix> proposals;
    Eigen::VectorXd frames_per_state = Eigen::VectorXd::Zero(s);
    for (const VariationalParams& q : *posteriors) {
      const int frames = q.num_frames();
      Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(frames, s);
      Eigen::VectorXd features(lags * k + 1);
      for (int t = config.max_lag(); t < frames; ++t) {
        for (int j = 0; j < lags; ++j) features.segment(j * k, k) = q.mean.row(t - config.lags[j]).transpose();
        features(lags * k) = 1.0;
        for (int state = 0; state < s; ++state) {
          const Eigen::VectorXd residual = q.mean.row(t).transpose() - coefficients[state] * features;
          cost(t, state) = residual.cwiseQuotient(sds[state]).squaredNorm() + 2 * sds[state].array().log().sum();
        }
        Eigen::Index current;
        q.state_prob.row(t).maxCoeff(&current);
        cost_now += cost(t, current);
      }
      RowMatrix proposal = q.state_prob;
      for (int t = 0; t < frames; ++t) {
        const int lo = std::max(config.max_lag(), t - kWindow), hi = std::min(frames - 1, std::max(lo, t + kWindow));
        Eigen::Index best;
        cost.middleRows(lo, hi - lo + 1).colwise().sum().minCoeff(&best);
        Eigen::Index previous;
        q.state_prob.row(t).maxCoeff(&previous);
        moved = moved || previous != best;
        proposal.row(t).setConstant((1.0 - options.state_confidence) / (s - 1));
        proposal(t, best) = options.state_confidence;
        frames_per_state(best) += 1;
      }
      proposals.push_back(std::move(proposal));
    }
    total_cost = cost_now;
    // Stop where a state would lose (nearly) all its frames, or nothing moves.
    if (iteration == options.regression_iterations || !moved || frames_per_state.minCoeff() < 2 * (lags * k + 1)) break;
    for (size_t n = 0; n < posteriors->size(); ++n) (*posteriors)[n].state_prob = proposals[n];
  }
  return total_cost;
}

// The first state assignment: k-means on each candidate feature set, refined by hard-EM over
// per-state regressions; the candidate whose regressions explain the latents best wins.
void assign_initial_states(const GenerativeParams& params, const InitializationOptions& options, std::mt19937_64* rng,
                           std::vector<VariationalParams>* posteriors) {
  const int s = params.config.num_states;
  if (s == 1) {
    for (auto& q : *posteriors) q.state_prob = RowMatrix::Ones(q.num_frames(), 1);
    return;
  }
  const Eigen::VectorXd scale = params.emission_matrix().colwise().norm().transpose();
  // States are discovered with first-order regressions whatever the model's lags: with more
  // lags one regression can follow the motion both ways (the pendulum's swing), so any split
  // would explain the data equally well, and the split found would be arbitrary.
  ModelConfig discovery = params.config;
  discovery.lags = {1};
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<RowMatrix> best;
  for (const RowMatrix& features : candidate_state_features(*posteriors, scale)) {
    set_hard_states(kmeans(features, s, options, rng), s, options.state_confidence, posteriors);
    const double cost = refine_states_by_regression(discovery, options, posteriors);
    // The first candidate is kept whatever its cost: a NaN cost compares false with everything,
    // and with none kept `best` stayed empty and was indexed below (the segfault of a fit on
    // data whose squares overflowed).
    if (best.empty() || cost < best_cost) {
      best_cost = cost;
      best.clear();
      for (const auto& q : *posteriors) best.push_back(q.state_prob);
    }
  }
  for (size_t n = 0; n < posteriors->size(); ++n) (*posteriors)[n].state_prob = best[n];
}

void assign_random_states(int num_states, double confidence, std::mt19937_64* rng,
                          std::vector<VariationalParams>* posteriors) {
  long frames = 0;
  for (const auto& q : *posteriors) frames += q.num_frames();
  std::uniform_int_distribution<int> pick(0, num_states - 1);
  std::vector<int> labels(frames);
  for (int& l : labels) l = pick(*rng);
  if (num_states == 1) {
    for (auto& q : *posteriors) q.state_prob = RowMatrix::Ones(q.num_frames(), 1);
    return;
  }
  set_hard_states(labels, num_states, confidence, posteriors);
}

void set_square(double* block, const Eigen::MatrixXd& m) {
  const long k = m.rows();
  for (long r = 0; r < k; ++r) {
    for (long c = 0; c < k; ++c) block[r * k + c] = m(r, c);
  }
}

// Plants a linear autoregression into one state's transition weights.
void plant_transition(const TransitionLayout& layout, const Eigen::MatrixXd& coefficients, const Eigen::VectorXd& sd,
                      double* w) {
  const int k = layout.latent_dim();
  const Eigen::VectorXd bias = coefficients.col(coefficients.cols() - 1);
  const Eigen::VectorXd log_sd = sd.array().log();
  auto lag_matrix = [&](int j) { return Eigen::MatrixXd(coefficients.block(0, j * k, k, k)); };
  if (layout.type() == TransitionType::kLinear) {
    for (int j = 0; j < layout.num_lags(); ++j) set_square(w + layout.linear(j), lag_matrix(j));
    Eigen::Map<Eigen::VectorXd>(w + layout.linear_bias(), k) = bias;
    Eigen::Map<Eigen::VectorXd>(w + layout.log_sd_head(), k) = log_sd;
    return;
  }
  // MLP: FC_{s,l} = L_l, FC_s = identity with bias c; with PReLU slope 1 it is exactly the
  // linear model, and the slope and biases are free to bend it during the fit.
  for (int j = 0; j < layout.num_lags(); ++j) set_square(w + layout.lag_hidden(j), lag_matrix(j));
  set_square(w + layout.output(), Eigen::MatrixXd::Identity(k, k));
  Eigen::Map<Eigen::VectorXd>(w + layout.output() + k * k, k) = bias;
  Eigen::Map<Eigen::VectorXd>(w + layout.log_sd_head() + k * k, k) = log_sd;
  w[layout.hidden_slope()] = 1.0;
  w[layout.head_slope()] = 0.25;
  if (layout.type() == TransitionType::kGated) {
    for (int j = 0; j < layout.num_lags(); ++j) set_square(w + layout.linear(j), lag_matrix(j));
    Eigen::Map<Eigen::VectorXd>(w + layout.linear_bias(), k) = bias;
    Eigen::Map<Eigen::VectorXd>(w + layout.gate() + k * k, k).setConstant(-2.0);  // gate starts mostly linear
    w[layout.hidden_slope()] = 0.25;
  }
}

// Reads the linear autoregression of one state's weights: the linear part of a linear or gated
// transition; of a Table 1 network (which has none), the lag layers and output bias that
// plant_transition wrote, i.e. exact for a network as planted.
void read_linear_part(const TransitionLayout& layout, const double* w, Eigen::MatrixXd* coefficients, Eigen::VectorXd* log_sd) {
  const int k = layout.latent_dim(), lags = layout.num_lags();
  const bool mlp = layout.type() == TransitionType::kMlp;
  coefficients->resize(k, lags * k + 1);
  for (int j = 0; j < lags; ++j) {
    const int at = mlp ? layout.lag_hidden(j) : layout.linear(j);
    for (int r = 0; r < k; ++r) {
      for (int c = 0; c < k; ++c) (*coefficients)(r, j * k + c) = w[at + r * k + c];
    }
  }
  const int bias = mlp ? layout.output() + k * k : layout.linear_bias();
  coefficients->col(lags * k) = Eigen::Map<const Eigen::VectorXd>(w + bias, k);
  const int gamma = layout.type() == TransitionType::kLinear ? layout.log_sd_head() : layout.log_sd_head() + k * k;
  *log_sd = Eigen::Map<const Eigen::VectorXd>(w + gamma, k);
}

// One state's weights in layout `to`, planted from the linear part of weights in layout `from`.
std::vector<double> replant_linear_part(const TransitionLayout& from, const std::vector<double>& w, const TransitionLayout& to) {
  Eigen::MatrixXd coefficients;
  Eigen::VectorXd log_sd;
  read_linear_part(from, w.data(), &coefficients, &log_sd);
  std::vector<double> out(to.size(), 0.0);
  plant_transition(to, coefficients, log_sd.array().exp(), out.data());
  return out;
}

// Each state's transition: the linear autoregression of its frames (by q(s)), planted.
void plant_state_transitions(const std::vector<VariationalParams>& posteriors, GenerativeParams* params) {
  const TransitionLayout layout = params->layout();
  for (int s = 0; s < params->config.num_states; ++s) {
    Eigen::MatrixXd coefficients;
    Eigen::VectorXd sd;
    fit_state_autoregression(params->config, posteriors, s, &coefficients, &sd);
    plant_transition(layout, coefficients, sd, params->transition[s].data());
  }
}

void initialize_switching(const std::vector<VariationalParams>& posteriors, GenerativeParams* params) {
  const int s = params->config.num_states;
  Eigen::MatrixXd counts = Eigen::MatrixXd::Ones(s, s);  // add-one smoothing
  Eigen::VectorXd first = Eigen::VectorXd::Ones(s);
  for (const auto& q : posteriors) {
    first += q.state_prob.row(0).transpose();
    for (int t = 1; t < q.num_frames(); ++t) counts += q.state_prob.row(t - 1).transpose() * q.state_prob.row(t);
  }
  for (int from = 0; from < s; ++from) {
    for (int to = 0; to < s; ++to) params->switch_bias[from][to] = std::log(counts(from, to) / counts.row(from).sum());
  }
  for (int i = 0; i < s; ++i) params->initial_state_logits[i] = std::log(first(i) / first.sum());
}

// The prior of the first max(lags) latents starts at the latents' marginal distribution
// (about N(0, I) after PCA): broad enough for any sequence start.
void initialize_latent_prior(const std::vector<VariationalParams>& posteriors, GenerativeParams* params) {
  const int k = params->config.latent_dim;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(k), sum_sq = Eigen::VectorXd::Zero(k);
  long count = 0;
  for (const auto& q : posteriors) {
    sum += q.mean.colwise().sum().transpose();
    sum_sq += q.mean.array().square().colwise().sum().matrix().transpose();
    count += q.num_frames();
  }
  const Eigen::VectorXd mean = sum / static_cast<double>(count);
  const Eigen::VectorXd sd = (sum_sq / static_cast<double>(count) - mean.cwiseAbs2()).cwiseMax(1e-4).cwiseSqrt();
  for (int t = 0; t < params->config.max_lag(); ++t) {
    for (int i = 0; i < k; ++i) {
      params->initial_latent[t][i] = mean(i);
      params->initial_latent[t][k + i] = std::log(sd(i));
    }
  }
}

}  // namespace

std::string to_string(InitializationMethod method) { return method == InitializationMethod::kRandom ? "random" : "pca"; }

InitializationMethod parse_initialization_method(const std::string& text) {
  if (text == "pca") return InitializationMethod::kPca;
  if (text == "random") return InitializationMethod::kRandom;
  throw InputError("--init: expected pca or random, got '" + text + "'");
}

VariationalParams project_onto_emission(const GenerativeParams& params, const RowMatrix& data) {
  const Eigen::MatrixXd w = params.emission_matrix();
  const Eigen::VectorXd b = params.emission_bias();
  const int k = params.config.latent_dim, d = params.num_channels;
  const double ridge = kProjectionRidge * (w.squaredNorm() / std::max(k, 1) + 1e-12);
  VariationalParams q;
  q.mean = RowMatrix::Zero(data.rows(), k);
  q.log_sd = RowMatrix::Zero(data.rows(), k);
  q.state_prob = RowMatrix::Constant(data.rows(), params.config.num_states, 1.0 / params.config.num_states);
  const Eigen::MatrixXd full_gram = w.transpose() * w;
  for (long t = 0; t < data.rows(); ++t) {
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(k, k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k);
    bool all_observed = true;
    for (int c = 0; c < d; ++c) {
      if (std::isnan(data(t, c))) {
        all_observed = false;
        continue;
      }
      rhs += w.row(c).transpose() * (data(t, c) - b(c));
    }
    if (all_observed) {
      gram = full_gram;
    } else {
      for (int c = 0; c < d; ++c) {
        if (!std::isnan(data(t, c))) gram += w.row(c).transpose() * w.row(c);
      }
    }
    gram.diagonal().array() += ridge;
    q.mean.row(t) = gram.ldlt().solve(rhs).transpose();
    // Posterior sd under a flat prior: obs_sd / sqrt(diag(W_o^T W_o)), capped at 1 (the prior scale).
    for (int i = 0; i < k; ++i) q.log_sd(t, i) = std::min(0.0, std::log(params.obs_sd) - 0.5 * std::log(gram(i, i)));
  }
  return q;
}

VariationalParams initial_posterior(const GenerativeParams& params, const RowMatrix& data, bool causal) {
  if (!data.array().isNaN().any()) return project_onto_emission(params, data);
  return project_onto_emission(params, causal ? fill_hold_last(data) : fill_linear(data));
}

void assign_states(const std::vector<RowMatrix>& state_prob, double confidence, GenerativeParams* params,
                   std::vector<VariationalParams>* posteriors) {
  const int s = params->config.num_states;
  const double floor = (1.0 - confidence) / std::max(s - 1, 1);
  for (size_t n = 0; n < posteriors->size(); ++n) {
    RowMatrix q = state_prob[n].cwiseMax(floor);
    q = q.array().colwise() / q.rowwise().sum().array();
    (*posteriors)[n].state_prob = q;
    (*posteriors)[n].state_transition.resize(0, 0);
  }
  initialize_switching(*posteriors, params);
}

void initialize_from_states(const std::vector<RowMatrix>& state_prob, double confidence, GenerativeParams* params,
                            std::vector<VariationalParams>* posteriors) {
  assign_states(state_prob, confidence, params, posteriors);
  plant_state_transitions(*posteriors, params);
}

void initialize_model(const std::vector<const RowMatrix*>& data, const InitializationOptions& options, std::mt19937_64* rng,
                      GenerativeParams* params, std::vector<VariationalParams>* posteriors) {
  const bool random = options.method == InitializationMethod::kRandom;
  if (random) {
    random_emission(data, rng, params);
  } else {
    fit_pca(data, options, rng, params);
  }
  // Normalised data in the supported range (value_range.h) gives a finite emission; say so
  // here rather than let NaNs run through every later step.
  if (!params->emission_matrix().allFinite() || !params->emission_bias().allFinite()) {
    throw std::runtime_error("initialisation: the data's principal directions are not finite (values beyond the supported range?)");
  }
  posteriors->clear();
  params->obs_sd = 1.0;
  for (const RowMatrix* x : data) posteriors->push_back(initial_posterior(*params, *x));
  params->obs_sd = observation_sd(*params, data, *posteriors, options.min_obs_sd);
  for (size_t n = 0; n < data.size(); ++n) (*posteriors)[n] = initial_posterior(*params, *data[n]);

  initialize_latent_prior(*posteriors, params);
  if (!options.initial_assignment) {
    const int s = params->config.num_states;
    for (auto& q : *posteriors) q.state_prob = RowMatrix::Constant(q.num_frames(), s, 1.0 / s);
    return;
  }
  if (random) {
    assign_random_states(params->config.num_states, options.state_confidence, rng, posteriors);
  } else {
    assign_initial_states(*params, options, rng, posteriors);
  }
  plant_state_transitions(*posteriors, params);
  initialize_switching(*posteriors, params);
}

GenerativeParams linear_part_of(const GenerativeParams& params) {
  GenerativeParams linear = params;
  linear.config.transition = TransitionType::kLinear;
  for (int s = 0; s < params.config.num_states; ++s) {
    linear.transition[s] = replant_linear_part(params.layout(), params.transition[s], linear.layout());
  }
  return linear;
}

void plant_linear_transitions(const GenerativeParams& linear, GenerativeParams* params) {
  const ModelConfig config = params->config;
  *params = linear;
  params->config = config;
  const TransitionLayout to = params->layout();
  for (int s = 0; s < config.num_states; ++s) {
    params->transition[s] = replant_linear_part(linear.layout(), linear.transition[s], to);
    // Slope 1 makes the network the linear model itself, so the switch changes nothing.
    params->transition[s][to.hidden_slope()] = 1.0;
  }
}

// Also sets each posterior's q(s) to the one state (the caller keeps the assignment).
GenerativeParams one_state_part_of(const GenerativeParams& params, std::vector<VariationalParams>* posteriors) {
  ModelConfig config = params.config;
  config.num_states = 1;
  GenerativeParams single = GenerativeParams::zeros(config, params.num_channels);
  single.group_begin = params.group_begin;
  single.emission = params.emission;
  single.obs_sd = params.obs_sd;
  single.initial_latent = params.initial_latent;
  for (VariationalParams& q : *posteriors) {
    q.state_prob = RowMatrix::Ones(q.num_frames(), 1);
    q.state_transition.resize(0, 0);
  }
  Eigen::MatrixXd coefficients;
  Eigen::VectorXd sd;
  fit_state_autoregression(config, *posteriors, 0, &coefficients, &sd);
  plant_transition(single.layout(), coefficients, sd, single.transition[0].data());
  return single;
}

void spread_one_state(const GenerativeParams& single, GenerativeParams* params) {
  params->emission = single.emission;
  params->obs_sd = single.obs_sd;
  params->initial_latent = single.initial_latent;
  for (std::vector<double>& w : params->transition) w = single.transition[0];
}

}  // namespace switchdyn
