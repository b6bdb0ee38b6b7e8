#pragma once
/// @file
/// Following the formation through a stream of readings (docs/tracking.md): a hidden Markov
/// model over the formations whose emissions are the specific method's per-reading likelihoods
/// (or, with a window, the tempered likelihoods of the mean of the last readings) and whose
/// transitions follow the neighbour graph, filtered forward, or smoothed over a fixed lag.
///
/// The split is the Identifier's: the Identifier is shared and immutable, a Tracker holds one
/// stream's state (its own Workspaces, the filter's vectors), so run one Tracker per thread
/// over one Identifier. Update allocates nothing.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "cfid/model/wrench.hpp"
#include "cfid/offline/neighbours.hpp"
#include "cfid/online/identify.hpp"

namespace cfid {

/// The default probability r that the formation changes between two readings: a formation held
/// for about a second at a 1 kHz sensor rate (docs/tracking.md).
inline constexpr double kDefaultSwitchRate = 1e-3;
/// The default share of a change that goes to a formation that is not a neighbour, spread evenly
/// over all of them, so that no change is impossible.
inline constexpr double kDefaultJumpShare = 0.01;
/// The default probability that a reading is an outlier that no formation's model explains
/// (a knock, a sensor glitch): its emission is then the same for every formation, so one such
/// reading cannot flip the answer.
inline constexpr double kDefaultOutlierProbability = 1e-3;
/// The largest fixed lag accepted: ten seconds at 1 kHz. A Tracker keeps lag + 1 single-reading
/// answers (a Workspace each, some 100 kB for a few hundred formations) and its backward pass
/// costs lag steps per reading, so a longer lag would cost memory and time without bound.
inline constexpr int kMaxLag = 10'000;
/// The largest window accepted (TrackOptions::window): ten seconds at 1 kHz, as kMaxLag.
inline constexpr int kMaxWindow = 10'000;

/// The hidden Markov model's parameters.
struct TrackOptions {
  /// r, the probability of a change per reading, in (0, 1). A formation i stays with probability
  /// 1 - r, moves to each of its k neighbours with probability r (1 - jump_share) / k, and to
  /// each other formation with r jump_share / (n - 1) (r / (n - 1) when it has no neighbour).
  double switch_rate = kDefaultSwitchRate;
  /// The share of a change spread over all other formations, in (0, 1].
  double jump_share = kDefaultJumpShare;
  /// δ, the probability that a reading is an outlier, in [0, 1): each emission is the model's
  /// likelihood mixed with δ times the largest likelihood of that reading.
  double outlier_probability = kDefaultOutlierProbability;
  /// L: the answer for reading t is given after reading t + L, from readings 0..t+L (a
  /// fixed-lag smoother; 0 filters), in [0, kMaxLag].
  int lag = 0;
  /// Whether each answer ranks the formations and the feature sets and lists `also_consistent`
  /// (TrackResult). Their cost grows with the formations (most of the answer's, docs/tracking.md);
  /// a control loop that needs only the posterior and the best formation can turn it off.
  bool rank = true;
  /// W, the readings over which a formation's load is taken as persistent, in [1, kMaxWindow].
  /// With W = 1 the emission of reading t is its own likelihood under the identification model.
  /// With W > 1 it is the likelihood of the mean of the last m = min(t + 1, W) readings, whose
  /// error has covariance Σ/m, raised to the power 1/m (docs/tracking.md): a load that persists
  /// over a dwell then pays a nested formation's Occam factor once per window instead of once
  /// per reading, while the evidence of its distance from a cone still adds up reading by
  /// reading. The mean's error is close to Gaussian whatever the sensor's noise, so its
  /// likelihoods are those of Gaussian noise of the sensor's covariance: one more count of the
  /// cones per reading (no fits or rankings).
  int window = 1;
};

/// Checks the options.
/// @throws cfid::Error naming the option out of range.
void CheckTrackOptions(const TrackOptions& options);

/// The tracker's answer for one reading.
struct TrackResult {
  /// The reading answered, counted from the last Reset.
  std::size_t index = 0;
  /// `none` when no formation fits the reading on its own (the single-reading case `none`),
  /// else `unique` when the tracked best's probability is at least kDecisiveConfidence,
  /// `several` otherwise.
  IdentifyCase identify_case = IdentifyCase::kNone;
  /// Per hypothesis (indexed as Identifier::names): P(formation at `index` | readings 0..index
  /// + lag), summing to 1.
  Eigen::VectorXd confidence;
  /// The tracked best hypothesis: the largest `confidence` (ties: the lower dimension, then the
  /// library's order); `ranked.front()` when ranked.
  std::size_t best = 0;
  /// The hypotheses by `confidence`, best first, ties as for `best`. Empty unless
  /// TrackOptions::rank, as are `feature_sets` and `also_consistent`.
  std::vector<std::size_t> ranked;
  /// Every feature set by its summed `confidence`, best first (ties in the order of their best
  /// formation in `ranked`).
  std::vector<FeatureSetResult> feature_sets;
  /// The hypotheses that strictly contain the tracked best one's cone and fit the reading on its
  /// own (goodness of fit at least the significance), in the order of `ranked`.
  std::vector<std::size_t> also_consistent;
  /// The single-reading answer for the same reading (its confidences are not filtered).
  const IdentifyResult* single = nullptr;
};

/// A hidden Markov model over an Identifier's formations, fed one reading at a time.
///
/// Invariant: the filtered posterior is a probability vector over Identifier::size()
/// formations; the last `lag` readings' single-reading answers and emissions are kept.
class Tracker {
 public:
  /// @param identifier the formations, with their neighbour graph (Identifier::neighbours());
  ///   must outlive the Tracker; method specific.
  /// @throws cfid::Error if the method is not specific (the paper method has no likelihoods) or
  ///   CheckTrackOptions refuses the options.
  explicit Tracker(const Identifier& identifier, const TrackOptions& options = {});
  // Its answers point into its own Workspaces: moved, they stay valid; a copy would not be.
  Tracker(const Tracker&) = delete;
  Tracker& operator=(const Tracker&) = delete;
  Tracker(Tracker&&) = default;

  /// Starts a new sequence: every formation equally likely before its first reading.
  void Reset();

  /// Refuses what Identifier::CheckReading refuses and, with a window of W readings, a reading
  /// with a component beyond kMaxReadingBoxes / √W error-box half widths in C: the window's mean
  /// scaled by √m (Update) is at most √W times its largest reading, so every reading within
  /// this bound keeps it in the identifier's range. Update checks each reading so; a command
  /// checks a whole file first, to name the bad reading before answering any.
  /// @throws cfid::Error saying which component is wrong.
  void CheckReading(const Wrench& g_hat_S) const;

  /// Identifies the next reading (sensor frame) and updates the filter.
  /// @return the answer for reading t - lag, or nullptr while fewer than lag + 1 readings have
  ///   arrived since the last Reset; valid until the next call
  /// @throws cfid::Error if CheckReading refuses the reading; the filter's state is then
  ///   unchanged.
  const TrackResult* Update(const Wrench& g_hat_S);

  /// Updates the filter with the next reading, identified by the caller: `identified` holds
  /// Identify(identifier, identified, reading) with this Tracker's Identifier. The Tracker keeps
  /// that identification (it swaps the workspace into its own) and hands back in `identified` a
  /// workspace of the same Identifier, for the caller to identify the reading after; so one
  /// thread can identify the next reading while another filters this one. Update(g_hat_S) is
  /// Identify into the Tracker's own workspace, then this.
  /// @return as Update(g_hat_S)
  /// @throws cfid::Error if `identified` holds no complete identification by this Tracker's
  ///   Identifier (never identified, by another Identifier, or handed back by a Tracker since),
  ///   or if CheckReading refuses its reading, or the identifier refuses the window's mean
  ///   (non-finite, once the sum of W readings overflows); `identified` then still holds its
  ///   identification.
  const TrackResult* Update(Workspace& identified);

  /// At the end of a sequence: the answer for the oldest reading not yet answered, smoothed
  /// with the readings that followed it, or nullptr when every reading has been answered.
  const TrackResult* Flush();

  /// P(formation at t | readings 0..t) after the last Update (uniform after Reset).
  [[nodiscard]] const Eigen::VectorXd& filtered() const { return next_ == 0 ? uniform_ : alpha_[Slot(next_ - 1)]; }
  [[nodiscard]] const TrackOptions& options() const { return options_; }

 private:
  // The slot of reading t in the rings.
  [[nodiscard]] std::size_t Slot(std::size_t t) const { return t % slots_; }
  // The filter's step for reading next_, identified in its slot's workspace.
  const TrackResult* Filter();
  // The emissions of reading next_ into e: from its own identification, or with a window, from
  // the likelihoods of its window's mean under Gaussian noise.
  void Emit(Eigen::VectorXd& e);
  // e from the log likelihoods in `identified` (Identifier::ComputeLogLikelihoods, or a whole
  // identification; the confidences where no cone explains any sample) raised to `power`,
  // scaled so that the largest is 1, each mixed with the outlier's flat emission.
  void EmitFrom(const Workspace& identified, double power, Eigen::VectorXd& e) const;
  // prediction = T^T p: one step of the chain from distribution p (p and prediction apart from
  // scratch_).
  void Predict(const Eigen::VectorXd& p, Eigen::VectorXd& prediction);
  // back = T v: the backward message through one step.
  void Propagate(const Eigen::VectorXd& v, Eigen::VectorXd& back) const;
  // The answer for reading t from the readings up to `last`.
  const TrackResult* Answer(std::size_t t, std::size_t last);
  // The best hypothesis of `posterior` (TrackResult::best), in one pass.
  [[nodiscard]] std::size_t Best(const Eigen::VectorXd& posterior) const;
  // Ranks `posterior` into result_.ranked and result_.feature_sets; returns the best.
  std::size_t Rank(const Eigen::VectorXd& posterior);

  const Identifier& identifier_;
  TrackOptions options_;
  std::size_t slots_;
  // With a window: the last W readings (sensor frame; reading t at t mod W), their sum
  // (recomputed from them every W readings, so that rounding does not build up) and the
  // workspace of its mean's likelihoods.
  std::vector<Wrench> window_;
  Wrench window_sum_ = Wrench::Zero();
  std::optional<Workspace> window_workspace_;
  // Per slot (reading t in slot t mod (lag + 1)): its single-reading answer, in its own
  // workspace, the filtered posterior, and the emissions.
  std::vector<Workspace> workspaces_;
  std::vector<const IdentifyResult*> single_;
  std::vector<Eigen::VectorXd> alpha_;
  std::vector<Eigen::VectorXd> emission_;
  double stay_ = 1;           // 1 - r (1 for a single formation)
  double negligible_ = 0;     // a log likelihood ratio whose emission is δ to rounding
  Eigen::VectorXd move_;  // per formation: r (1 - jump share) / k to each of its k neighbours
  Eigen::VectorXd jump_;  // per formation: its probability to each other formation
  // The neighbour graph in one block (formation i's neighbours are neighbour_[neighbour_start_[i]]
  // up to neighbour_start_[i + 1]): each reading's identification evicts the filter's data from
  // the cache, and a list per formation would cost a miss each.
  std::vector<std::uint32_t> neighbour_start_, neighbour_;
  Eigen::VectorXd uniform_, prediction_, beta_, scratch_;
  std::size_t next_ = 0;      // readings since Reset
  std::size_t answered_ = 0;  // answers given since Reset
  TrackResult result_;
  // The ranking's keys, in the order of the last answer: a hypothesis's confidence, and its
  // place among equal confidences (its cone's dimension, then its index: dimension << 32 | index).
  struct RankKey {
    double confidence;
    std::uint64_t order;
  };
  std::vector<RankKey> rank_keys_, rank_buffer_;  // and the sort's scratch (feature_sets.hpp)
  std::vector<std::size_t> rank_of_;  // a hypothesis's place in result_.ranked
  std::vector<std::size_t> feature_set_position_;
  std::vector<FeatureSetResult> feature_set_buffer_;
  std::vector<std::uint32_t> sort_starts_;
};

}  // namespace cfid
