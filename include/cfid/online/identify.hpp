#pragma once
/// @file
/// The online identifier (paper section 5.3, SPEC §3): which hypothesised contact formations are
/// consistent with a reading, ranked.
///
/// The split follows Pinocchio's Model / Data: an Identifier holds everything fixed (the
/// compiled cones laid out for the sensor, immutable, shareable between threads), a Workspace
/// holds every buffer one reading writes, and Identify(identifier, workspace, reading) allocates
/// nothing on the compiled route.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cfid/io/sensor.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/wrench.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/offline/neighbours.hpp"
#include "cfid/online/distance.hpp"
#include "cfid/online/evidence.hpp"
#include "cfid/online/membership.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "cfid/online/solid_angle.hpp"

namespace cfid {

/// The outcome of the nominal test (section 5.3).
enum class IdentifyCase {
  kUnique,   ///< the nominal reading lies in exactly one cone: that formation is the answer
  kNone,     ///< in no cone: formations ranked by box feasibility, then d_min (section 5.1)
  kSeveral,  ///< in several cones: those ranked by Monte Carlo confidence p_i / N (section 5.2)
};

/// "unique", "none" or "several".
[[nodiscard]] const char* to_string(IdentifyCase c);

/// How the formations are compared (docs/identification.md).
enum class IdentifyMethod {
  /// Section 5.3 as the paper states it: nominal membership, then d_min or Monte Carlo
  /// confidence. Of nested formations it names the largest almost always, since a
  /// lower-dimensional cone holds a noisy reading with probability zero.
  kPaper,
  /// The posterior of a stated generative model (docs/identification.md): per formation a prior
  /// over its contact wrenches that lets some contacts carry no load (a mixture over the cones
  /// nested in its own) and spreads evenly over its cone's directions (so of two nested cones
  /// the smaller is the likelier where both explain a reading), and the sensor's own noise,
  /// through the Monte Carlo set and the batched kernel; confidences are the posterior
  /// probabilities across all formations.
  kSpecific,
};

/// "paper" or "specific".
[[nodiscard]] const char* to_string(IdentifyMethod method);

/// The method named `name` ("paper" or "specific").
/// @throws cfid::Error for any other name.
[[nodiscard]] IdentifyMethod ParseIdentifyMethod(const std::string& name);

/// The specific method's case `unique` needs this posterior probability for the best formation.
inline constexpr double kDecisiveConfidence = 0.99;

/// The specific method's default significance: a formation whose goodness of fit is below it
/// does not fit the reading.
inline constexpr double kDefaultSignificance = 1e-6;

/// The largest reading accepted, in error-box half widths per component in C.
inline constexpr double kMaxReadingBoxes = 1e12;

/// The default membership tolerance, in error-box units (see membership.hpp): the value that
/// gave the paper method its best accuracy on the evaluation sets (docs/results.md). 1e-6 is
/// the paper's membership literally, to within rounding.
inline constexpr double kDefaultTolerance = 2.5;

/// The default N of each method. The specific method's halves the cost of a reading against the
/// paper's N with calibration and log loss unchanged within their spread (docs/results.md).
inline constexpr int kDefaultPaperSamples = 4096;
inline constexpr int kDefaultSpecificSamples = 2048;

/// The specific method's defaults, chosen by measurement (docs/results.md): the load prior's
/// η₁, η₂ and q (LoadPrior), and the directions per cone of its solid angle.
inline constexpr double kDefaultSingleContactPrior = 0.05;
inline constexpr double kDefaultDominantContactPrior = 0.15;
inline constexpr double kDefaultUnloadedProbability = 0.02;
inline constexpr int kDefaultSolidAngleDirections = 4096;

/// Parameters of the identification.
struct IdentifyOptions {
  /// How formations are compared.
  IdentifyMethod method = IdentifyMethod::kSpecific;
  /// Membership tolerance τ in units of the error box, >= 0: the largest weighted distance from
  /// a reading to a cone's linear hull that still counts as in it (membership.hpp gives the exact
  /// meaning). A lower-dimensional cone holds a noisy reading with probability zero when τ is
  /// numerically small; the default lets it hold the readings that noise within the box could
  /// have produced from it.
  double tolerance = kDefaultTolerance;
  /// N, the size of the Monte Carlo set F (eq. 40), >= 1; 0 for the method's default,
  /// kDefaultPaperSamples or kDefaultSpecificSamples (Identifier::options() holds the value
  /// used).
  int samples = 0;
  /// Seed of F. Method paper: reading `index` draws its own set, ReadingSeed(seed, index).
  /// Method specific: one set of sensor errors is drawn when the Identifier is built and
  /// shifted to each reading, so that an answer does not depend on the reading's index; the
  /// solid angles' directions are drawn from it too.
  std::uint64_t seed = 0;
  /// Method specific: the goodness of fit below which a formation does not fit, in (0, 1).
  double significance = kDefaultSignificance;
  /// Method specific: η, the prior probability that one contact carries all of a formation's
  /// load, in [0, 1).
  double single_contact_prior = kDefaultSingleContactPrior;
  /// Method specific: η₂, the prior probability that one contact carries most of a formation's
  /// load, the others together at most the library's dominant share of it (LoadPrior), in
  /// [0, 1); η₁ + η₂ < 1.
  double dominant_contact_prior = kDefaultDominantContactPrior;
  /// Method specific: q, the prior probability that a contact carries no load (when the load is
  /// not on one or mostly one contact), in [0, 1).
  double unloaded_probability = kDefaultUnloadedProbability;
  /// Method specific: the directions drawn for each cone's solid angle, >= 16.
  int solid_angle_directions = kDefaultSolidAngleDirections;
  /// Skip the work that cannot change the answer (docs/identification.md, "Pruning"): a cone
  /// that a proven lower bound on its distance puts out of the reach of every sample is not
  /// counted (its count is 0) nor tested nominally (the reading is not in it), and the
  /// specific method solves for d_noise only where the goodness of fit decides something (the
  /// best formation, the ones that may contain it and fit, and any needed to tell whether
  /// anything fits). The answer is the same as without pruning; the fields left uncomputed
  /// are empty. false computes every field of every hypothesis.
  bool prune = true;
};

/// What identification found for one hypothesis. Fields a case or method does not compute are
/// empty.
struct HypothesisResult {
  /// Index of the hypothesis in Identifier::names().
  std::size_t hypothesis = 0;
  /// The dimension of the hypothesis's cone, 1..6.
  int dimension = 0;
  /// Whether the nominal reading's `-ĝ_C` is in the cone, within the tolerance.
  bool nominal_in_cone = false;
  /// Case none: whether the error box meets the cone (eqs. 29–32): from the face form's
  /// least-distance program when compiled, by LP otherwise.
  std::optional<bool> box_feasible;
  /// Case none: the weighted distance from ĝ_C to the cone of consistent readings (eq. 35
  /// with constraints 36, 37 and 39), in error-box units with the default Q.
  std::optional<double> d_min;
  /// Case none, compiled and box-feasible formations: the distance to the cone intersected with
  /// the box (eqs. 34–39).
  std::optional<double> d_min_box;
  /// Method specific: the whitened distance from the reading to the cone of consistent
  /// readings, in noise standard deviations (the distance with Q = NoiseCovariance^-1). Empty
  /// when pruning (IdentifyOptions::prune) left it unsolved: then the goodness of fit is proven
  /// below the significance, or is not needed for the answer.
  std::optional<double> d_noise;
  /// Method specific: the goodness of fit, P(chi-square >= d_noise²) with
  /// ResidualDegreesOfFreedom(dimension) degrees of freedom; empty with d_noise.
  std::optional<double> fit;
  /// Method specific: `log p(reading | formation)` under the model, up to a constant common to
  /// all formations; -infinity when no sample of F is explained by any cone of its mixture.
  std::optional<double> log_likelihood;
  /// Method paper, case several, the candidates: p_i / N. Method specific, every formation: the
  /// posterior probability from the log evidences (they sum to 1).
  std::optional<double> confidence;
};

/// A feature set's share of the answer: the formations that differ only in their pose, together.
struct FeatureSetResult {
  /// Index of the feature set in Identifier::feature_set_name().
  std::size_t feature_set = 0;
  /// Method specific: the sum of its formations' confidences (the posterior of the set).
  /// Method paper: the largest of them (the shares of F in cones overlap, so they do not add).
  /// Empty when none of them has one.
  std::optional<double> confidence;
};

/// The answer for one reading: the case and every hypothesis, best first (by confidence, then
/// the lower dimension, then the library's order; method paper: as section 5.3 ranks each
/// case, then the library's order). With the specific
/// method the case is `none` when no formation fits (no sample of F is explained by any cone,
/// or no goodness of fit reaches the significance), `unique` when the best formation fits and
/// its confidence is at least kDecisiveConfidence, `several` otherwise.
struct IdentifyResult {
  IdentifyCase identify_case = IdentifyCase::kNone;
  std::vector<HypothesisResult> ranked;
  /// The formations whose cones strictly contain the best one's (compiled ones, by the
  /// library's nesting) and that fit the reading (method specific: goodness of fit at least the
  /// significance; method paper: nominally in the cone, or box-feasible in case none), in the
  /// order of `ranked`: a vertex-face answer lists face-face, which explains the reading too
  /// with three corners unloaded.
  std::vector<std::size_t> also_consistent;
  /// Every feature set (FeatureSetName), by confidence (FeatureSetResult), best first; ties (and
  /// sets with no confidence) in the order of their best formation in `ranked`.
  std::vector<FeatureSetResult> feature_sets;
};

class Workspace;

/// The fixed part of identification: hypotheses prepared for one sensor model and one set of
/// options. Compiled hypotheses are tested by face form; hypotheses without a face form by LP.
///
/// Invariant: names are unique; immutable after construction.
class Identifier {
 public:
  /// @param library compiled hypotheses (face-form route)
  /// @param uncompiled hypotheses with no face form (LP route), may be empty
  /// @throws cfid::Error if there is no hypothesis, a name repeats, or an option is out of range.
  Identifier(const Library& library, const std::vector<ContactFormation>& uncompiled,
             const SensorModel& sensor, const IdentifyOptions& options = {});

  [[nodiscard]] std::size_t size() const { return hypotheses_.size(); }
  [[nodiscard]] const std::string& name(std::size_t i) const { return hypotheses_[i].name; }
  /// Hypothesis i's short label (ContactFormation::label), empty when it has none.
  [[nodiscard]] const std::string& label(std::size_t i) const { return hypotheses_[i].label; }
  [[nodiscard]] bool compiled(std::size_t i) const { return hypotheses_[i].compiled; }
  [[nodiscard]] const SensorModel& sensor() const { return sensor_; }
  /// The dimension of hypothesis i's cone.
  [[nodiscard]] int dimension(std::size_t i) const { return hypotheses_[i].hull.dimension(); }
  /// Method specific: the cones the priors mix (each hypothesis's own first, in order, then one
  /// per contact that no one-contact hypothesis already is, and the hypotheses' dominant-contact
  /// cones).
  [[nodiscard]] std::size_t cone_count() const { return components_.size(); }
  /// Cone c's name: its hypothesis's, `contact j of NAME` for contact j of hypothesis NAME, or
  /// `contact j of NAME dominant` for that contact's dominant-contact cone.
  [[nodiscard]] const std::string& cone_name(std::size_t c) const { return components_[c].name; }
  /// Cone c's solid angle within its hull, in the sensor's whitened metric (EstimateSolidAngle).
  [[nodiscard]] const SolidAngle& cone_solid_angle(std::size_t c) const { return components_[c].solid_angle; }
  /// Method specific: hypothesis i's prior as a mixture over the cones (LoadMixture); its own
  /// cone is cone i.
  [[nodiscard]] const std::vector<MixtureTerm>& mixture(std::size_t i) const { return hypotheses_[i].mixture; }
  /// The hypotheses whose cones strictly contain hypothesis i's: by the library's nesting, and
  /// (method specific) for hypotheses without a face form, by that of the face forms converted
  /// when the Identifier was built.
  [[nodiscard]] const std::vector<std::size_t>& containers(std::size_t i) const {
    return hypotheses_[i].containers;
  }
  /// The hypotheses' neighbour graph (neighbours.hpp): the library's, extended to the
  /// hypotheses without a face form by ComputeNeighbours over all of them.
  [[nodiscard]] const NeighbourGraph& neighbours() const { return neighbours_; }
  /// The number of distinct feature sets (FeatureSetName) among the hypotheses.
  [[nodiscard]] std::size_t feature_set_count() const { return feature_set_names_.size(); }
  /// Feature set k's name, numbered in the order their first hypothesis appears.
  [[nodiscard]] const std::string& feature_set_name(std::size_t k) const { return feature_set_names_[k]; }
  /// The feature set of hypothesis i.
  [[nodiscard]] std::size_t feature_set(std::size_t i) const { return feature_set_[i]; }

  /// Checks that Identify accepts a sensor-frame reading: every component finite, and in C
  /// within kMaxReadingBoxes error-box half widths of zero (beyond that no sensor reads, and the
  /// LPs and distances lose all precision).
  /// @throws cfid::Error saying which component is wrong.
  void CheckReading(const Wrench& g_hat_S) const;
  [[nodiscard]] const IdentifyOptions& options() const { return options_; }

 private:
  friend class Workspace;
  friend class Tracker;
  friend const IdentifyResult& Identify(const Identifier&, Workspace&, const Wrench&,
                                        std::uint64_t);
  struct Hypothesis;
  // The LP's absolute tolerance for reading g in C.
  [[nodiscard]] double LpTolerance(const Wrench& g) const;
  // Whether -x is in h's cone within the tolerance (membership.hpp), x a reading or a sample:
  // by face form when compiled, else the same test with an LP for its second half.
  [[nodiscard]] bool Contains(const Hypothesis& h, const Wrench& x, double lp_tolerance) const;
  void IdentifyPaper(Workspace& workspace, const Wrench& g_hat_S, std::uint64_t index) const;
  void IdentifySpecific(Workspace& workspace, const Wrench& g_hat_S) const;
  // CheckReading for a reading that a Tracker's window of `window` readings will average: the
  // window's mean scaled by √m is at most √window times its largest reading, so each must be
  // within kMaxReadingBoxes / √window half widths (less a margin for the sum's rounding).
  void CheckReadingIn(const Wrench& g_hat_S, int window) const;
  // Whose noise a likelihood is under: the sensor's own, or Gaussian noise of the sensor's
  // covariance, which is what the mean of a Tracker's window of readings has whatever the
  // sensor's noise (a Gaussian sensor's are the same).
  enum class Noise { kSensor, kGaussian };
  // Method specific, the first step of IdentifySpecific: every hypothesis's log likelihood of
  // reading g (in C) under `noise`, into the workspace's result in the library's order (every
  // other field empty) and its largest_log_likelihood_. All a Tracker's window needs of its mean.
  void ComputeLogLikelihoods(Workspace& workspace, const Wrench& g, Noise noise) const;
  // Method specific, after ComputeLogLikelihoods: every hypothesis's confidence, in the library's
  // order, from the log likelihoods or, when no cone explains any sample, from the closed form
  // (which solves each hypothesis's fit); the largest is 1 before they are normalised.
  void ComputeConfidences(Workspace& workspace) const;
  // Fills the result's also_consistent list for the best formation.
  void ListAlsoConsistent(Workspace& workspace) const;
  // Whether hypothesis i fits the workspace's reading (method specific: its goodness of fit,
  // solved if needed, is at least the significance; method paper: nominally in its cone or
  // box-feasible). After Identify with that workspace.
  [[nodiscard]] bool Fits(Workspace& workspace, std::size_t i) const;
  // Method specific: solves for r's d_noise and fit unless they are known, or (`bounded`) the
  // lower bound on d_noise proves the fit below the significance.
  void SolveFit(Workspace& workspace, HypothesisResult& r, bool bounded) const;
  // Fills the result's feature sets from its ranked hypotheses.
  void RankFeatureSets(Workspace& workspace) const;

  // A cone of the specific method's mixtures: a hypothesis's own, or one contact's alone.
  struct Component {
    std::string name;
    WeightedHull noise_hull;  // the hull in the whitened noise metric
    // Its face form for the samples of F whose projection onto the hull is in the cone: every
    // cone under Gaussian noise (the sensor's, or Noise::kGaussian), and a full-dimensional cone
    // under bounded noise.
    BatchedFaceForm projected;
    // Bounded noise, a lower-dimensional cone: the slice of the error box by its hull.
    HullSlice slice;
    SolidAngle solid_angle;
    double log_density;       // LogConeDensity
    EnclosingCircularCone bound;  // in the noise metric
  };
  struct Hypothesis {
    std::string name;
    std::string label;  // the formation's short label, or empty
    bool compiled;
    std::optional<FaceForm> face_form;  // the library's, or (method specific) converted when built
    std::vector<FaceForm> dominant;     // its dominant-contact cones' face forms, likewise
    SpanForm span;
    WeightedCone cone;        // in the error-box weight Q (d_min)
    WeightedCone noise_cone;  // whitened by the noise covariance (d_noise)
    WeightedHull hull;
    BatchedFaceForm face;  // empty without a face form
    EnclosingCircularCone bound;  // in Q, for the nominal test
    std::vector<MixtureTerm> mixture;     // its prior (specific)
    std::vector<std::size_t> containers;  // hypotheses whose cones strictly contain its
  };
  // log p(reading | cone c) up to the prior density's part, with `errors` the noise set (noise_,
  // or for Noise::kGaussian under uniform noise gaussian_errors_) and `gaussian` whether it is
  // Gaussian: from the share of the noise set (Gaussian noise, full-dimensional cones) or of the
  // ball of hull points (bounded noise) that the cone explains; -infinity when it explains none.
  [[nodiscard]] double LogNoiseLikelihood(const Component& c, const Wrench& g, const MonteCarloSet& errors,
                                          bool gaussian, Workspace& workspace) const;
  void BuildSpecificModel(const Nesting& nesting, const std::vector<ContactFormation>& uncompiled,
                          const Library& library);

  std::vector<Hypothesis> hypotheses_;
  // Per hypothesis, its feature set: apart from the (large) Hypotheses, so that ranking an answer
  // reads one small array, not a cache line of each Hypothesis that the reading's work evicted.
  std::vector<std::size_t> feature_set_;
  std::vector<Component> components_;
  MonteCarloSet noise_;  // method specific: sensor errors in C, shifted to each reading
  // Uniform noise: Gaussian errors in C of the same covariance, for Noise::kGaussian (with
  // Gaussian noise noise_ serves).
  MonteCarloSet gaussian_errors_;
  // Bounded noise: per hull dimension k < 6, points uniform in the k-ball that holds the slice
  // of any error box by a hull through its reading's projection (radius sqrt 18 whitened).
  std::vector<MonteCarloSet> hull_balls_;
  bool gaussian_noise_ = false;
  // The largest whitened norm of a sample of noise_, and the hull balls' radius: no sample
  // reaches a cone farther than that from the reading (with no hull ball, 0).
  double noise_reach_ = 0;
  // The largest whitened norm of a sample of gaussian_errors_.
  double gaussian_reach_ = 0;
  double hull_ball_reach_ = 0;
  double dominant_share_ = kDefaultDominantShare;  // the library's
  std::vector<std::string> feature_set_names_;
  NeighbourGraph neighbours_;
  SensorModel sensor_;
  Eigen::Matrix<double, 6, 6> noise_weight_;  // NoiseCovariance(sensor_)^-1
  IdentifyOptions options_;
};

/// Every buffer one reading writes, sized for one Identifier. Not shared between threads: give
/// each thread its own.
class Workspace {
 public:
  explicit Workspace(const Identifier& identifier);

 private:
  friend class Identifier;
  friend class Tracker;
  friend const IdentifyResult& Identify(const Identifier&, Workspace&, const Wrench&,
                                        std::uint64_t);
  // The Identifier whose Identify wrote result_ last; null before (and when a Tracker hands a
  // workspace back: Tracker::Update(Workspace&)).
  const Identifier* identified_by_ = nullptr;
  MonteCarloSet samples_;
  KernelScratch scratch_;  // the kernel's rows (BatchedFaceForm::CountContained)
  DistanceWorkspace distance_;
  std::vector<std::size_t> feature_set_position_;  // a set's place in result_.feature_sets
  std::vector<FeatureSetResult> feature_set_buffer_;  // and the sort's scratch (feature_sets.hpp)
  std::vector<std::uint32_t> sort_starts_;
  std::vector<double> component_log_likelihood_;
  std::vector<double> d_noise_bound_;  // method specific, per hypothesis: a lower bound on d_noise
  // Method specific: the largest of result_'s log likelihoods (-infinity when no cone explains a
  // sample), which a Tracker's emissions are scaled by.
  double largest_log_likelihood_ = -std::numeric_limits<double>::infinity();
  Wrench reading_ = Wrench::Zero();    // the reading in C
  Wrench reading_S_ = Wrench::Zero();  // and as given, in the sensor frame (a Tracker's window)
  std::vector<std::size_t> rank_of_;  // a hypothesis's place in result_.ranked
  IdentifyResult result_;
};

/// Identifies the formation of one reading (section 5.3).
/// @param identifier the hypotheses, sensor and options
/// @param workspace scratch memory built from `identifier`
/// @param g_hat_S the reading in the sensor frame
/// @param index the reading's index in its stream (selects its Monte Carlo seed)
/// @return the result, stored in `workspace` (valid until its next use)
/// @throws cfid::Error if Identifier::CheckReading refuses the reading.
const IdentifyResult& Identify(const Identifier& identifier, Workspace& workspace,
                               const Wrench& g_hat_S, std::uint64_t index = 0);

}  // namespace cfid
