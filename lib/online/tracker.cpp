#include "cfid/online/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "cfid/common/error.hpp"
#include "online/feature_sets.hpp"

namespace cfid {
namespace {

void Require(bool ok, const char* what, double value) {
  if (ok) return;
  std::ostringstream out;
  out << what << " (got " << value << ")";
  throw Error(out.str());
}

}  // namespace

void CheckTrackOptions(const TrackOptions& options) {
  Require(options.switch_rate > 0 && options.switch_rate < 1, "the switch rate must be in (0, 1)",
          options.switch_rate);
  Require(options.jump_share > 0 && options.jump_share <= 1, "the jump share must be in (0, 1]",
          options.jump_share);
  Require(options.outlier_probability >= 0 && options.outlier_probability < 1,
          "the outlier probability must be in [0, 1)", options.outlier_probability);
  Require(options.lag >= 0 && options.lag <= kMaxLag,
          ("the lag must be a whole number of readings in [0, " + std::to_string(kMaxLag) + "]").c_str(),
          options.lag);
  Require(options.window >= 1 && options.window <= kMaxWindow,
          ("the window must be a whole number of readings in [1, " + std::to_string(kMaxWindow) + "]").c_str(),
          options.window);
}

Tracker::Tracker(const Identifier& identifier, const TrackOptions& options)
    : identifier_(identifier), options_(options), slots_(0) {
  CFID_THROW_UNLESS(identifier.options().method == IdentifyMethod::kSpecific,
                    "tracking needs the specific method's likelihoods (the paper method has none)");
  CheckTrackOptions(options);
  const std::size_t n = identifier.size();
  if (options.window > 1) {
    window_.assign(static_cast<std::size_t>(options.window), Wrench::Zero());
    window_workspace_.emplace(identifier);
  }
  const NeighbourGraph& graph = identifier.neighbours();
  CFID_DEMAND(graph.size() == n);
  slots_ = static_cast<std::size_t>(options.lag) + 1;
  workspaces_.reserve(slots_);
  for (std::size_t s = 0; s < slots_; ++s) workspaces_.emplace_back(identifier);
  single_.assign(slots_, nullptr);
  alpha_.assign(slots_, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n)));
  emission_.assign(slots_, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n)));
  const double r = options.switch_rate;
  stay_ = n > 1 ? 1 - r : 1.0;
  move_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  jump_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  neighbour_start_.assign(1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    neighbour_.insert(neighbour_.end(), graph.neighbours(i).begin(), graph.neighbours(i).end());
    neighbour_start_.push_back(static_cast<std::uint32_t>(neighbour_.size()));
  }
  for (std::size_t i = 0; n > 1 && i < n; ++i) {
    const std::size_t k = graph.neighbours(i).size();
    move_[i] = k > 0 ? r * (1 - options.jump_share) / static_cast<double>(k) : 0.0;
    jump_[i] = (k > 0 ? r * options.jump_share : r) / static_cast<double>(n - 1);
    // A jump that underflows would make changes impossible, and a reading that rules out every
    // reachable formation would leave nothing to normalise.
    CFID_THROW_UNLESS(jump_[i] >= std::numeric_limits<double>::min(),
                      "the switch rate times the jump share is too small for " + std::to_string(n) +
                          " formations (a change to a non-neighbour would underflow)");
  }
  // Below δ 2^-60 a likelihood adds less than half a unit in the last place of δ.
  negligible_ = options.outlier_probability > 0 ? std::log(options.outlier_probability) - 60 * std::log(2.0)
                                                : -std::numeric_limits<double>::infinity();
  uniform_ = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(n), 1.0 / static_cast<double>(n));
  prediction_.resize(static_cast<Eigen::Index>(n));
  beta_.resize(static_cast<Eigen::Index>(n));
  scratch_.resize(static_cast<Eigen::Index>(n));
  result_.confidence.resize(static_cast<Eigen::Index>(n));
  // An unranked tracker needs none of the ranking's buffers (Reset's loop is then empty).
  if (options.rank) {
    result_.ranked.resize(n);
    result_.feature_sets.resize(identifier.feature_set_count());
    result_.also_consistent.reserve(n);
    rank_keys_.resize(n);
    rank_buffer_.resize(n);
    feature_set_buffer_.resize(identifier.feature_set_count());
    sort_starts_.resize(internal::kConfidenceBuckets + 1);
    rank_of_.resize(n);
    feature_set_position_.resize(identifier.feature_set_count());
  }
  Reset();
}

void Tracker::Reset() {
  next_ = 0;
  answered_ = 0;
  window_sum_.setZero();
  for (std::size_t i = 0; i < rank_keys_.size(); ++i) {
    rank_keys_[i] = {0.0, static_cast<std::uint64_t>(identifier_.dimension(i)) << 32 | i};
  }
}

// Into formation j: it stayed, or came from a neighbour i (move_i), or jumped from any other
// formation i (jump_i): J - jump_j p_j with J = Σ_i jump_i p_i.
void Tracker::Predict(const Eigen::VectorXd& p, Eigen::VectorXd& prediction) {
  scratch_ = move_.cwiseProduct(p);
  prediction = (stay_ - jump_.array()) * p.array() + jump_.dot(p);
  for (std::size_t j = 0; j + 1 < neighbour_start_.size(); ++j) {
    double in = 0;
    for (std::uint32_t k = neighbour_start_[j]; k < neighbour_start_[j + 1]; ++k) in += scratch_[neighbour_[k]];
    prediction[static_cast<Eigen::Index>(j)] += in;
  }
}

// From formation i: Σ_j T(i, j) v_j = stay v_i + move_i Σ_{j ~ i} v_j + jump_i (S - v_i).
void Tracker::Propagate(const Eigen::VectorXd& v, Eigen::VectorXd& back) const {
  const double total = v.sum();
  for (std::size_t i = 0; i + 1 < neighbour_start_.size(); ++i) {
    double neighbours = 0;
    for (std::uint32_t k = neighbour_start_[i]; k < neighbour_start_[i + 1]; ++k) neighbours += v[neighbour_[k]];
    const Eigen::Index u = static_cast<Eigen::Index>(i);
    back[u] = stay_ * v[u] + move_[u] * neighbours + jump_[u] * (total - v[u]);
  }
}

void Tracker::CheckReading(const Wrench& g_hat_S) const {
  identifier_.CheckReadingIn(g_hat_S, options_.window);
}

const TrackResult* Tracker::Update(const Wrench& g_hat_S) {
  CheckReading(g_hat_S);
  Identify(identifier_, workspaces_[Slot(next_)], g_hat_S, next_);
  return Filter();
}

const TrackResult* Tracker::Update(Workspace& identified) {
  CFID_THROW_UNLESS(identified.identified_by_ == &identifier_,
                    "Tracker::Update: the workspace holds no identification by this tracker's identifier");
  CheckReading(identified.reading_S_);
  std::swap(identified, workspaces_[Slot(next_)]);
  identified.identified_by_ = nullptr;  // the reading it holds has been filtered, or is stale
  try {
    return Filter();
  } catch (...) {
    // Refused (the window's mean, beyond what CheckReading bounds): the caller keeps its
    // identification, to try again or not.
    std::swap(identified, workspaces_[Slot(next_)]);
    identified.identified_by_ = &identifier_;
    throw;
  }
}

const TrackResult* Tracker::Filter() {
  const std::size_t t = next_;
  const std::size_t slot = Slot(t);
  single_[slot] = &workspaces_[slot].result_;
  Eigen::VectorXd& e = emission_[slot];
  Emit(e);
  Eigen::VectorXd& alpha = alpha_[slot];
  if (t == 0) {
    alpha = uniform_.cwiseProduct(e);
  } else {
    Predict(alpha_[Slot(t - 1)], prediction_);
    alpha = prediction_.cwiseProduct(e);
  }
  alpha /= alpha.sum();
  ++next_;
  if (t < static_cast<std::size_t>(options_.lag)) return nullptr;
  return Answer(t - static_cast<std::size_t>(options_.lag), t);
}

void Tracker::Emit(Eigen::VectorXd& e) {
  if (options_.window == 1) {
    EmitFrom(workspaces_[Slot(next_)], 1.0, e);
    return;
  }
  // The mean of the last m readings has error covariance Σ/m, close to Gaussian whatever the
  // sensor's noise; scaled by √m it is a reading with Gaussian noise of covariance Σ, and since a
  // cone and its radial prior are invariant under scaling, its likelihood is the mean's up to a
  // factor m³ common to every formation.
  const std::size_t w = window_.size();
  const std::size_t t = next_;
  const Wrench& reading = workspaces_[Slot(t)].reading_S_;
  Wrench& oldest = window_[t % w];
  const std::size_t m = std::min(t + 1, w);
  Wrench sum;
  if (t % w == w - 1) {
    // Every W readings from the readings themselves, so that rounding does not build up.
    sum = reading;
    for (std::size_t k = 0; k < w; ++k) {
      if (k != t % w) sum += window_[k];
    }
  } else {
    sum = window_sum_ + reading - (t >= w ? oldest : Wrench::Zero());
  }
  const double count = static_cast<double>(m);
  // The likelihoods are all the emission needs (not the ranking, fits and feature sets of an
  // answer), unless no cone explains any sample: then the closed form's confidences.
  const Wrench scaled = sum * (1 / std::sqrt(count));
  identifier_.CheckReading(scaled);
  Workspace& model = *window_workspace_;
  identifier_.ComputeLogLikelihoods(model, identifier_.sensor().frame.ToC(scaled), Identifier::Noise::kGaussian);
  if (model.largest_log_likelihood_ == -std::numeric_limits<double>::infinity()) identifier_.ComputeConfidences(model);
  oldest = reading;
  window_sum_ = sum;
  EmitFrom(model, 1 / count, e);
}

void Tracker::EmitFrom(const Workspace& identified, double power, Eigen::VectorXd& e) const {
  // Scaled so that the largest is 1: the likelihoods, or where no cone explains any sample, the
  // closed form that stands in for them (the result's confidences: normalised and ranked after
  // an identification, with the largest 1 and in the library's order after a window's
  // Identifier::ComputeConfidences); each mixed with the outlier's flat emission.
  const IdentifyResult& result = identified.result_;
  const double largest = identified.largest_log_likelihood_;
  const bool explained = largest > -std::numeric_limits<double>::infinity();
  double top = 1;
  if (!explained) {
    top = 0;
    for (const HypothesisResult& r : result.ranked) top = std::max(top, *r.confidence);
  }
  const double delta = options_.outlier_probability;
  for (const HypothesisResult& r : result.ranked) {
    double& emission = e[static_cast<Eigen::Index>(r.hypothesis)];
    if (explained && !(power * (*r.log_likelihood - largest) > negligible_)) {
      emission = delta;  // what (1 - δ) L + δ rounds to, without the exponential
    } else if (explained) {
      emission = (1 - delta) * std::exp(power * (*r.log_likelihood - largest)) + delta;
    } else {
      const double share = *r.confidence / top;
      emission = (1 - delta) * (power == 1 ? share : std::pow(share, power)) + delta;
    }
  }
}

const TrackResult* Tracker::Flush() {
  if (answered_ == next_) return nullptr;
  return Answer(answered_, next_ - 1);
}

const TrackResult* Tracker::Answer(std::size_t t, std::size_t last) {
  // The backward message through readings last..t+1, normalised at each step (only its shape
  // matters), then the posterior of reading t.
  Eigen::VectorXd& posterior = result_.confidence;
  posterior = alpha_[Slot(t)];
  if (last > t) {
    beta_.setOnes();
    for (std::size_t m = last; m > t; --m) {
      scratch_ = emission_[Slot(m)].cwiseProduct(beta_);
      Propagate(scratch_, beta_);
      beta_ /= beta_.maxCoeff();
    }
    posterior = posterior.cwiseProduct(beta_);
    posterior /= posterior.sum();
  }
  const std::size_t best = options_.rank ? Rank(posterior) : Best(posterior);
  Workspace& workspace = workspaces_[Slot(t)];
  const IdentifyResult& single = *single_[Slot(t)];
  result_.best = best;
  if (options_.rank) {
    result_.also_consistent.clear();
    for (std::size_t j : identifier_.containers(best)) {
      if (identifier_.Fits(workspace, j)) result_.also_consistent.push_back(j);
    }
    std::sort(result_.also_consistent.begin(), result_.also_consistent.end(),
              [&](std::size_t a, std::size_t b) { return rank_of_[a] < rank_of_[b]; });
  }
  result_.identify_case = single.identify_case == IdentifyCase::kNone ? IdentifyCase::kNone
                          : posterior[static_cast<Eigen::Index>(best)] >= kDecisiveConfidence &&
                                  identifier_.Fits(workspace, best)
                              ? IdentifyCase::kUnique
                              : IdentifyCase::kSeveral;
  result_.index = t;
  result_.single = &single;
  answered_ = t + 1;
  return &result_;
}

std::size_t Tracker::Best(const Eigen::VectorXd& posterior) const {
  std::size_t best = 0;
  for (Eigen::Index i = 1; i < posterior.size(); ++i) {
    const double p = posterior[i], q = posterior[static_cast<Eigen::Index>(best)];
    const auto u = static_cast<std::size_t>(i);
    if (p > q || (p == q && identifier_.dimension(u) < identifier_.dimension(best))) best = u;
  }
  return best;
}

std::size_t Tracker::Rank(const Eigen::VectorXd& posterior) {
  // The previous answer's order, sorted again.
  constexpr std::uint64_t kIndex = 0xffffffff;
  for (RankKey& key : rank_keys_) key.confidence = posterior[static_cast<Eigen::Index>(key.order & kIndex)];
  internal::SortByConfidence(
      rank_keys_, rank_buffer_, sort_starts_, [](const RankKey& key) { return key.confidence; },
      [](const RankKey& a, const RankKey& b) {
        return a.confidence != b.confidence ? a.confidence > b.confidence : a.order < b.order;
      });
  std::vector<std::size_t>& ranked = result_.ranked;
  for (std::size_t k = 0; k < ranked.size(); ++k) {
    ranked[k] = static_cast<std::size_t>(rank_keys_[k].order & kIndex);
    rank_of_[ranked[k]] = k;
  }
  internal::RankFeatureSets(
      ranked.size(), [&](std::size_t k) { return ranked[k]; }, [&](std::size_t h) { return identifier_.feature_set(h); },
      [&](std::size_t k) { return std::optional<double>(rank_keys_[k].confidence); }, internal::SumOfPosteriors,
      result_.feature_sets, feature_set_position_, feature_set_buffer_, sort_starts_);
  return ranked.front();
}

}  // namespace cfid
