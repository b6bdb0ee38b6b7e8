#include "cfid/online/identify.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "cfid/common/error.hpp"
#include "cfid/online/evidence.hpp"
#include "cfid/online/lp.hpp"
#include "common/random.hpp"
#include "offline/exact_face_form.hpp"
#include "offline/nesting_exact.hpp"
#include "online/feature_sets.hpp"

namespace cfid {
namespace {

// The largest Monte Carlo set accepted: 2^24 samples already take 800 MB of workspace.
constexpr int kMaxSamples = 1 << 24;
// Every sample counts for a cone's hull whatever its distance to it (that distance's density is
// Gaussian, or there is none).
constexpr double kUnboundedTolerance = std::numeric_limits<double>::max();
// In whitened units bounded noise fills a rotated cube of half-width sqrt 3 (its covariance is
// the identity), whose corners are sqrt 18 from its centre: every slice of an error box by a hull
// lies within that of the reading's projection.
const double kHullBallRadius = std::sqrt(18.0);
constexpr std::uint64_t kHullBallStream = 0x48554c4c42414c4cULL;  // "HULLBALL"
// A solid angle is re-estimated with 4 times the directions, at most twice, while its relative
// standard error exceeds this.
constexpr double kSolidAngleError = 0.1;
constexpr int kSolidAngleRefinements = 2;
// The solid angles' directions come from streams of the seed apart from the noise set's.
constexpr std::uint64_t kSolidAngleStream = 0x534f4c4944414e47ULL;  // "SOLIDANG"

// Pruning's margins: the whitened hull distance less this share of the reading's norm (its
// rounding), and a fit proven below the significance by this relative margin.
constexpr double kHullDistanceMargin = 1e-9;
constexpr double kFitMargin = 1e-9;

// Relative tolerance on the LP optima, which are in the units of the reading.
constexpr double kLpRelativeTolerance = 1e-9;

// The columns of `points` in the order of a Morton curve through a 16-level grid over their
// bounding box: the kernel's passes then hold nearby points, which tend to fail a cone's rows
// together, so that a pass stops early (a count does not depend on the order).
Eigen::Matrix<double, 6, Eigen::Dynamic> InSpatialOrder(const Eigen::Matrix<double, 6, Eigen::Dynamic>& points) {
  if (points.cols() == 0) return points;
  const Wrench lower = points.rowwise().minCoeff();
  const Wrench extent = (points.rowwise().maxCoeff() - lower).cwiseMax(1e-300);
  std::vector<std::pair<std::uint32_t, Eigen::Index>> keys;
  for (Eigen::Index s = 0; s < points.cols(); ++s) {
    std::uint32_t key = 0;
    int cell[6];
    for (int i = 0; i < 6; ++i) {
      cell[i] = std::min(15, static_cast<int>(16 * (points(i, s) - lower[i]) / extent[i]));
    }
    for (int bit = 3; bit >= 0; --bit) {
      for (int i = 0; i < 6; ++i) key = (key << 1) | ((cell[i] >> bit) & 1);
    }
    keys.emplace_back(key, s);
  }
  std::sort(keys.begin(), keys.end());
  Eigen::Matrix<double, 6, Eigen::Dynamic> ordered(6, points.cols());
  for (std::size_t s = 0; s < keys.size(); ++s) ordered.col(static_cast<Eigen::Index>(s)) = points.col(keys[s].second);
  return ordered;
}

}  // namespace

const char* to_string(IdentifyMethod method) {
  switch (method) {
    case IdentifyMethod::kPaper: return "paper";
    case IdentifyMethod::kSpecific: return "specific";
  }
  return "?";
}

IdentifyMethod ParseIdentifyMethod(const std::string& name) {
  for (IdentifyMethod method : {IdentifyMethod::kPaper, IdentifyMethod::kSpecific}) {
    if (name == to_string(method)) return method;
  }
  throw Error("unknown identification method '" + name + "' (expected paper or specific)");
}

const char* to_string(IdentifyCase c) {
  switch (c) {
    case IdentifyCase::kUnique: return "unique";
    case IdentifyCase::kNone: return "none";
    case IdentifyCase::kSeveral: return "several";
  }
  return "?";
}

Identifier::Identifier(const Library& library, const std::vector<ContactFormation>& uncompiled,
                       const SensorModel& sensor, const IdentifyOptions& options)
    : sensor_(sensor), options_(options) {
  if (!(std::isfinite(options.tolerance) && options.tolerance >= 0)) {
    std::ostringstream out;
    out << "tolerance must be finite and >= 0 (got " << options.tolerance << ")";
    throw Error(out.str());
  }
  CFID_THROW_UNLESS(options.samples >= 0 && options.samples <= kMaxSamples,
                    "samples must be in [1, " + std::to_string(kMaxSamples) + "], or 0 for the method's default (got " +
                        std::to_string(options.samples) + ")");
  if (options.samples == 0) {
    options_.samples = options.method == IdentifyMethod::kPaper ? kDefaultPaperSamples : kDefaultSpecificSamples;
  }
  if (!(options.significance > 0 && options.significance < 1)) {
    std::ostringstream out;
    out << "significance must be in (0, 1) (got " << options.significance << ")";
    throw Error(out.str());
  }
  auto require = [](bool ok, const char* what, double value) {
    if (ok) return;
    std::ostringstream out;
    out << what << " (got " << value << ")";
    throw Error(out.str());
  };
  require(options.single_contact_prior >= 0 && options.single_contact_prior < 1,
          "the single-contact prior must be in [0, 1)", options.single_contact_prior);
  require(options.dominant_contact_prior >= 0 && options.dominant_contact_prior < 1,
          "the dominant-contact prior must be in [0, 1)", options.dominant_contact_prior);
  require(options.single_contact_prior + options.dominant_contact_prior < 1,
          "the single-contact and dominant-contact priors must sum to less than 1",
          options.single_contact_prior + options.dominant_contact_prior);
  require(options.unloaded_probability >= 0 && options.unloaded_probability < 1,
          "the unloaded probability must be in [0, 1)", options.unloaded_probability);
  CFID_THROW_UNLESS(options.solid_angle_directions >= 16 && options.solid_angle_directions <= kMaxSamples,
                    "solid-angle directions must be in [16, " + std::to_string(kMaxSamples) + "] (got " +
                        std::to_string(options.solid_angle_directions) + ")");
  CFID_THROW_UNLESS(library.size() + uncompiled.size() > 0, "there is no hypothesis to test");
  noise_weight_ = NoiseCovariance(sensor).inverse();
  noise_weight_ = (0.5 * (noise_weight_ + noise_weight_.transpose())).eval();
  CFID_THROW_UNLESS(noise_weight_.allFinite(),
                    "the sensor's noise covariance has no finite inverse (sigma or bounds out of range)");
  std::set<std::string> names;
  std::map<std::string, std::size_t> feature_sets;
  // The library's formations, then the hypotheses converted here, with their exact rows (for
  // the nesting of the converted ones).
  std::vector<CompiledFormation> converted(library.formations());
  if (library.size() > 0) dominant_share_ = library.dominant_share();
  std::vector<std::optional<internal::RationalFaceRows>> rows(library.size());
  auto add = [&](const ContactFormation& formation, const CompiledFormation* compiled) {
    CFID_THROW_UNLESS(names.insert(formation.name()).second,
                      "duplicate hypothesis name '" + formation.name() + "'");
    SpanForm span = compiled != nullptr ? compiled->span : MakeSpanForm(formation);
    // The specific method's Monte Carlo needs every cone's face form: a hypothesis without one
    // is converted here (exactly, as `cfid compile` would), which one LP per sample and reading
    // would cost thousands of times over.
    std::optional<FaceForm> own_face;
    std::vector<FaceForm> dominant = compiled != nullptr ? compiled->dominant : std::vector<FaceForm>();
    if (compiled == nullptr && options.method == IdentifyMethod::kSpecific) {
      rows.push_back(internal::ExactFaceRows(formation, internal::ExactMethod::kAuto));
      own_face = internal::OnlineFaceForm(formation, *rows.back());
      dominant = ComputeDominantFaceForms(formation, dominant_share_);
      converted.push_back(CompiledFormation{formation, span, *own_face, Arithmetic::kExact, dominant});
    }
    const FaceForm* face = compiled != nullptr ? &compiled->face : own_face ? &*own_face : nullptr;
    WeightedCone cone(span, face, sensor.Q);
    WeightedCone noise_cone(span, face, noise_weight_);
    WeightedHull hull(span.generators, sensor.Q, face != nullptr ? face->dimension() : -1);
    BatchedFaceForm batched =
        face != nullptr ? BatchedFaceForm(*face, hull, sensor.box.half_widths(), options.tolerance) : BatchedFaceForm();
    EnclosingCircularCone bound(span.generators, hull);
    const auto [set, is_new] = feature_sets.emplace(FeatureSetName(formation.name()), feature_sets.size());
    if (is_new) feature_set_names_.push_back(set->first);
    feature_set_.push_back(set->second);
    hypotheses_.push_back(Hypothesis{formation.name(), formation.label(), compiled != nullptr,
                                     face != nullptr ? std::optional<FaceForm>(*face) : std::nullopt,
                                     std::move(dominant), std::move(span),
                                     std::move(cone), std::move(noise_cone), std::move(hull),
                                     std::move(batched), std::move(bound), {}, {}});
  };
  for (const CompiledFormation& f : library.formations()) add(f.formation, &f);
  for (const ContactFormation& f : uncompiled) add(f, nullptr);
  if (uncompiled.empty()) {
    neighbours_ = library.neighbours();
  } else {
    std::vector<ContactFormation> all;
    for (const CompiledFormation& f : library.formations()) all.push_back(f.formation);
    all.insert(all.end(), uncompiled.begin(), uncompiled.end());
    neighbours_ = ComputeNeighbours(all);
  }
  // The nesting: the library's, extended to the converted hypotheses.
  const Nesting nesting = converted.size() > library.size()
                              ? internal::ComputeNesting(converted, std::move(rows), &library.nesting())
                              : library.nesting();
  for (std::size_t i = 0; i < nesting.size(); ++i) {
    for (std::uint32_t j : nesting.containers(i)) {
      if (nesting.StrictlyContains(j, i)) hypotheses_[i].containers.push_back(j);
    }
  }
  if (options.method == IdentifyMethod::kSpecific) BuildSpecificModel(nesting, uncompiled, library);
}

void Identifier::BuildSpecificModel(const Nesting& nesting, const std::vector<ContactFormation>& uncompiled,
                                    const Library& library) {
  gaussian_noise_ = sensor_.sigma.has_value();
  // The cones of the mixtures: each hypothesis's own, then one per contact that no one-contact
  // hypothesis already is. Every cone's solid angle from its own stream of the seed.
  std::uint64_t stream = 0;
  // The error box's rows R (|R e|_i <= 1 for every error e in C it holds).
  const ForceTransform T_f = sensor_.frame.force_transform();
  const Eigen::Matrix<double, 6, 6> box_rows =
      sensor_.bounds_S.has_value()
          ? Eigen::Matrix<double, 6, 6>(sensor_.bounds_S->cwiseInverse().asDiagonal() * T_f.inverse())
          : Eigen::Matrix<double, 6, 6>(sensor_.box.half_widths().cwiseInverse().asDiagonal());
  auto add_component = [&](std::string name, const SpanForm& span, const FaceForm& face) {
    Component c{std::move(name), WeightedHull(span.generators, noise_weight_, face.dimension()),
                BatchedFaceForm(), HullSlice(), SolidAngle(), 0.0, EnclosingCircularCone()};
    c.bound = EnclosingCircularCone(span.generators, c.noise_hull);
    // Every sample's projection onto the hull is tested (the hull distance's density is in
    // closed form for Gaussian noise, and there is none for a full-dimensional cone); bounded
    // noise slices a lower-dimensional cone's hull, and has the projection too for the Gaussian
    // errors of a Tracker window's mean (Noise::kGaussian).
    c.projected = BatchedFaceForm(face, c.noise_hull, sensor_.box.half_widths(), kUnboundedTolerance);
    if (!gaussian_noise_ && face.dimension() < 6) {
      c.slice = HullSlice(face, c.noise_hull.basis(), box_rows, sensor_.box.half_widths());
    }
    // Thin cones (a dominant-contact cone of many contacts is a sliver) get more directions,
    // until the estimate's relative standard error is within kSolidAngleError.
    const std::uint64_t seed = ReadingSeed(options_.seed ^ kSolidAngleStream, stream++);
    int directions = options_.solid_angle_directions;
    c.solid_angle = EstimateSolidAngle(span, face, noise_weight_, directions, seed);
    for (int round = 0; round < kSolidAngleRefinements &&
                        c.solid_angle.standard_error > kSolidAngleError * c.solid_angle.fraction;
         ++round) {
      directions = std::min(4 * directions, kMaxSamples);
      c.solid_angle = EstimateSolidAngle(span, face, noise_weight_, directions, seed);
    }
    c.log_density = LogConeDensity(c.noise_hull.dimension(), c.solid_angle.fraction);
    components_.push_back(std::move(c));
    return components_.size() - 1;
  };
  std::vector<const ContactFormation*> formations;
  for (const CompiledFormation& f : library.formations()) formations.push_back(&f.formation);
  for (const ContactFormation& f : uncompiled) formations.push_back(&f);
  for (const Hypothesis& h : hypotheses_) add_component(h.name, h.span, *h.face_form);  // cone i is hypothesis i's
  // The cone of each distinct contact.
  std::vector<std::pair<Contact, std::size_t>> contact_cones;
  auto same = [](const Contact& a, const Contact& b) {
    return a.point == b.point && a.normal == b.normal && a.mu == b.mu &&
           (a.mu == 0 || a.pyramid_sides == b.pyramid_sides) && a.tangent == b.tangent;
  };
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    if (formations[i]->contacts().size() == 1) contact_cones.emplace_back(formations[i]->contacts()[0], i);
  }
  auto cone_of = [&](const Contact& contact, const std::string& owner, std::size_t j) {
    for (const auto& [known, component] : contact_cones) {
      if (same(known, contact)) return component;
    }
    const ContactFormation alone("contact " + std::to_string(j) + " of " + owner, {contact});
    const FaceForm face = ComputeFaceForm(alone);
    const std::size_t component = add_component(alone.name(), MakeSpanForm(alone), face);
    contact_cones.emplace_back(contact, component);
    return component;
  };
  const LoadPrior prior{options_.single_contact_prior, options_.dominant_contact_prior,
                        options_.unloaded_probability};
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    std::vector<std::size_t> contacts, dominant;
    const std::vector<Contact>& own = formations[i]->contacts();
    for (std::size_t j = 0; j < own.size(); ++j) contacts.push_back(cone_of(own[j], hypotheses_[i].name, j));
    for (std::size_t j = 0; j < hypotheses_[i].dominant.size(); ++j) {
      dominant.push_back(add_component("contact " + std::to_string(j) + " of " + hypotheses_[i].name + " dominant",
                                       MakeDominantSpanForm(*formations[i], j, dominant_share_),
                                       hypotheses_[i].dominant[j]));
    }
    std::vector<std::pair<std::size_t, int>> nested;
    for (std::uint32_t j : nesting.nested(i)) {
      if (nesting.StrictlyContains(i, j)) {
        nested.emplace_back(j, static_cast<int>(formations[j]->contacts().size()));
      }
    }
    hypotheses_[i].mixture = LoadMixture(prior, i, contacts, dominant, nested);
  }
  // The noise set, in spatial order, and its reach.
  auto draw_errors = [&](const SensorModel& sensor, MonteCarloSet& set, double& reach) {
    MonteCarloSet drawn(options_.samples);
    drawn.Draw(sensor, Wrench::Zero(), options_.samples, options_.seed);
    Eigen::Matrix<double, 6, Eigen::Dynamic> errors(6, drawn.size());
    for (Eigen::Index s = 0; s < drawn.size(); ++s) errors.col(s) = drawn.sample(s);
    set = MonteCarloSet::FromSamples(InSpatialOrder(errors));
    reach = std::sqrt((errors.transpose() * noise_weight_).cwiseProduct(errors.transpose()).rowwise().sum().maxCoeff());
  };
  draw_errors(sensor_, noise_, noise_reach_);
  if (!gaussian_noise_) {
    // Standard deviations b/√3 where the noise is uniform within ±b: in the sensor frame when the
    // bounds are given there, else in C.
    SensorModel gaussian = sensor_;
    if (!sensor_.bounds_S.has_value()) gaussian.frame = SensorFrame();
    gaussian.sigma = (sensor_.bounds_S.has_value() ? *sensor_.bounds_S : sensor_.box.half_widths()) / std::sqrt(3.0);
    draw_errors(gaussian, gaussian_errors_, gaussian_reach_);
    hull_ball_reach_ = kHullBallRadius;
    internal::RandomStream random(options_.seed ^ kHullBallStream);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, Eigen::Dynamic> points = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, k == 0 ? 0 : options_.samples);
      for (Eigen::Index s = 0; k > 0 && s < points.cols(); ++s) {
        Eigen::VectorXd direction(k);
        for (int i = 0; i < k; ++i) direction[i] = random.Gaussian();
        points.col(s).head(k) = kHullBallRadius * std::pow(random.Uniform(), 1.0 / k) * direction.normalized();
      }
      hull_balls_.push_back(MonteCarloSet::FromSamples(InSpatialOrder(points)));
    }
  }
}


Workspace::Workspace(const Identifier& identifier)
    : samples_(identifier.options().method == IdentifyMethod::kPaper ? identifier.options().samples : 0) {
  Eigen::Index max_generators = 0;
  Eigen::Index max_face_rows = 0;
  std::size_t max_kernel_rows = 0;
  std::size_t max_containers = 0;
  for (const Identifier::Hypothesis& h : identifier.hypotheses_) {
    max_generators = std::max(max_generators, h.cone.generator_count());
    max_face_rows = std::max(max_face_rows, h.cone.face_row_count());
    max_kernel_rows = std::max(max_kernel_rows, h.face.row_count());
    max_containers = std::max(max_containers, h.containers.size());
  }
  for (const Identifier::Component& c : identifier.components_) {
    max_kernel_rows = std::max({max_kernel_rows, c.projected.row_count(), c.slice.row_count()});
  }
  scratch_.Reserve(max_kernel_rows);
  distance_ = DistanceWorkspace(max_generators, max_face_rows);
  feature_set_position_.resize(identifier.feature_set_count());
  feature_set_buffer_.resize(identifier.feature_set_count());
  sort_starts_.resize(internal::kConfidenceBuckets + 1);
  component_log_likelihood_.resize(identifier.components_.size());
  rank_of_.resize(identifier.size());
  d_noise_bound_.resize(identifier.size());
  result_.ranked.resize(identifier.size());
  result_.feature_sets.resize(identifier.feature_set_count());
  result_.also_consistent.reserve(max_containers);
}

void Identifier::CheckReading(const Wrench& g_hat_S) const { CheckReadingIn(g_hat_S, 1); }

void Identifier::CheckReadingIn(const Wrench& g_hat_S, int window) const {
  static constexpr const char* kNames[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  for (int i = 0; i < 6; ++i) {
    CFID_THROW_UNLESS(std::isfinite(g_hat_S[i]),
                      std::string("reading component ") + kNames[i] + " is not finite");
  }
  const Wrench g = sensor_.frame.ToC(g_hat_S);
  const double boxes = window == 1 ? kMaxReadingBoxes : kMaxReadingBoxes / std::sqrt(window) * (1 - 1e-9);
  for (int i = 0; i < 6; ++i) {
    if (!(std::abs(g[i]) <= boxes * sensor_.box.half_widths()[i])) {
      std::ostringstream out;
      out << "reading component " << kNames[i] << " is out of range";
      if (window > 1) out << " for a window of " << window << " readings";
      out << " (" << g[i] << " in C, more than " << kMaxReadingBoxes;
      if (window > 1) out << " / sqrt(" << window << ")";
      out << " error-box half widths of " << sensor_.box.half_widths()[i] << ")";
      throw Error(out.str());
    }
  }
}

double Identifier::LpTolerance(const Wrench& g) const {
  return kLpRelativeTolerance * (g.cwiseAbs().maxCoeff() + sensor_.box.half_widths().maxCoeff());
}

bool Identifier::Contains(const Hypothesis& h, const Wrench& x, double lp_tolerance) const {
  if (options_.prune && h.bound.WithinHull(-x) > 0) return false;
  if (h.face_form.has_value()) return h.face.Contains(x);
  return h.hull.Distance(x) <= options_.tolerance &&
         LpContains(h.span, -h.hull.Project(x), lp_tolerance);
}

void Identifier::IdentifyPaper(Workspace& workspace, const Wrench& g_hat_S,
                               std::uint64_t index) const {
  const Wrench g = sensor_.frame.ToC(g_hat_S);
  const double lp_tolerance = LpTolerance(g);
  auto& ranked = workspace.result_.ranked;
  auto contains = [&](const Hypothesis& h, const Wrench& x) { return Contains(h, x, lp_tolerance); };

  std::size_t inside = 0;
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    ranked[i] = HypothesisResult{};
    ranked[i].hypothesis = i;
    ranked[i].dimension = hypotheses_[i].hull.dimension();
    ranked[i].nominal_in_cone = contains(hypotheses_[i], g);
    inside += ranked[i].nominal_in_cone;
  }
  // Nominal members first, in library order.
  std::sort(ranked.begin(), ranked.end(), [](const HypothesisResult& a, const HypothesisResult& b) {
    if (a.nominal_in_cone != b.nominal_in_cone) return a.nominal_in_cone;
    return a.hypothesis < b.hypothesis;
  });

  if (inside == 1) {
    workspace.result_.identify_case = IdentifyCase::kUnique;
  } else if (inside == 0) {
    workspace.result_.identify_case = IdentifyCase::kNone;
    for (HypothesisResult& r : ranked) {
      const Identifier::Hypothesis& h = hypotheses_[r.hypothesis];
      r.d_min = h.cone.Distance(g, workspace.distance_);
      if (h.face_form.has_value()) {
        // The face form's least-distance program decides box feasibility too (it is infeasible
        // exactly when the box misses the cone), 100 times faster than cddlib's LP here.
        r.d_min_box = h.cone.FaceDistance(g, &sensor_.box, workspace.distance_);
        r.box_feasible = r.d_min_box.has_value();
      } else {
        r.box_feasible = LpBoxFeasible(h.span, sensor_.box, g, lp_tolerance);
      }
    }
    std::sort(ranked.begin(), ranked.end(), [](const HypothesisResult& a, const HypothesisResult& b) {
      if (*a.box_feasible != *b.box_feasible) return *a.box_feasible;
      if (*a.d_min != *b.d_min) return *a.d_min < *b.d_min;
      return a.hypothesis < b.hypothesis;
    });
  } else {
    workspace.result_.identify_case = IdentifyCase::kSeveral;
    MonteCarloSet& F = workspace.samples_;
    F.Draw(sensor_, g_hat_S, options_.samples, ReadingSeed(options_.seed, index));
    for (std::size_t k = 0; k < inside; ++k) {
      const Identifier::Hypothesis& h = hypotheses_[ranked[k].hypothesis];
      Eigen::Index count = 0;
      if (h.face_form.has_value()) {
        count = h.face.CountContained(F, Wrench::Zero(), workspace.scratch_);
      } else {
        for (Eigen::Index s = 0; s < F.size(); ++s) count += contains(h, F.sample(s));
      }
      ranked[k].confidence = static_cast<double>(count) / static_cast<double>(F.size());
    }
    std::sort(ranked.begin(), ranked.end(), [](const HypothesisResult& a, const HypothesisResult& b) {
      if (a.nominal_in_cone != b.nominal_in_cone) return a.nominal_in_cone;
      if (a.nominal_in_cone && *a.confidence != *b.confidence) return *a.confidence > *b.confidence;
      return a.hypothesis < b.hypothesis;
    });
  }
}

double Identifier::LogNoiseLikelihood(const Component& c, const Wrench& g, const MonteCarloSet& errors,
                                      bool gaussian, Workspace& workspace) const {
  const int k = c.noise_hull.dimension();
  Eigen::Index count, points;
  double log_measure;
  if (gaussian || k == 6) {
    count = c.projected.CountContained(errors, g, workspace.scratch_);
    points = errors.size();
    log_measure = gaussian ? LogGaussianDensity(6 - k, c.noise_hull.Distance(g)) : 0.0;
  } else {
    // The slice's measure: the ball's volume times the share of its points in it, over the
    // error box's volume (2 sqrt 3)^6 in whitened units.
    const MonteCarloSet& ball = hull_balls_[static_cast<std::size_t>(k)];
    count = c.slice.Count(ball, c.noise_hull.Project(g), g, workspace.scratch_);
    points = ball.size();
    log_measure = LogBallVolume(k, kHullBallRadius) - 6 * std::log(2 * std::sqrt(3.0));
  }
  if (count == 0) return -std::numeric_limits<double>::infinity();
  return std::log(static_cast<double>(count) / static_cast<double>(points)) + log_measure;
}

void Identifier::SolveFit(Workspace& workspace, HypothesisResult& r, bool bounded) const {
  if (r.fit.has_value()) return;
  const int dof = ResidualDegreesOfFreedom(r.dimension);
  if (bounded) {
    // The fit decreases with the distance: at the bound it is already below the significance
    // (with a margin for the rounding of both), so the solve could not make it fit.
    const double bound = workspace.d_noise_bound_[r.hypothesis];
    if (ChiSquareUpperTail(dof, bound * bound) < options_.significance * (1 - kFitMargin)) return;
  }
  const double d = hypotheses_[r.hypothesis].noise_cone.Distance(workspace.reading_, workspace.distance_);
  r.d_noise = d;
  r.fit = ChiSquareUpperTail(dof, d * d);
}

void Identifier::ComputeLogLikelihoods(Workspace& workspace, const Wrench& g, Noise noise) const {
  workspace.reading_ = g;
  // The noise set and its reach: the sensor's own, unless a uniform sensor's Gaussian one.
  const bool gaussian = gaussian_noise_ || noise == Noise::kGaussian;
  const bool own = gaussian_noise_ || noise == Noise::kSensor;
  const MonteCarloSet& errors = own ? noise_ : gaussian_errors_;
  const double reach = own ? noise_reach_ : gaussian_reach_;
  const double norm = std::sqrt(g.dot(noise_weight_ * g));
  const double minus_infinity = -std::numeric_limits<double>::infinity();
  // Each cone's likelihood (docs/identification.md): under Gaussian noise the share of the noise
  // set, shifted to the reading, whose projection lies in the cone times the closed-form density
  // of the hull distance; under bounded noise the measure of the box's slice by the hull inside
  // the cone (a full-dimensional cone: the share of the noise set in it); times its prior density.
  // Pruned: a cone whose distance from the reading (within its hull for the projected samples,
  // in all for the slice) is proven beyond every sample's reach explains none.
  for (std::size_t k = 0; k < components_.size(); ++k) {
    const Component& c = components_[k];
    bool reachable = true;
    if (options_.prune) {
      const double within = c.bound.WithinHull(-g);
      const bool projected = gaussian || c.noise_hull.dimension() == 6;
      // The hull distance counts for the slice's reach, and for a hypothesis's own cone in the
      // bound on its d_noise; the projected samples' reach ignores it.
      const double to_hull = !projected || k < hypotheses_.size()
                                 ? std::max(0.0, c.noise_hull.Distance(g) - kHullDistanceMargin * norm)
                                 : 0.0;
      reachable = projected ? within <= reach
                            : to_hull * to_hull + within * within <= hull_ball_reach_ * hull_ball_reach_;
      if (k < hypotheses_.size()) workspace.d_noise_bound_[k] = std::sqrt(to_hull * to_hull + within * within);
    }
    workspace.component_log_likelihood_[k] =
        reachable ? LogNoiseLikelihood(c, g, errors, gaussian, workspace) + c.log_density + LogRadialDensity(c.noise_hull.dimension(), norm)
                  : minus_infinity;
  }
  auto& ranked = workspace.result_.ranked;
  double best = minus_infinity;
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    const Hypothesis& h = hypotheses_[i];
    HypothesisResult& r = ranked[i];
    r = HypothesisResult{};
    r.hypothesis = i;
    r.dimension = h.hull.dimension();
    // log Σ w_c L_c over the mixture, scaled by its largest term.
    double largest = minus_infinity;
    for (const MixtureTerm& t : h.mixture) {
      if (t.weight > 0) largest = std::max(largest, workspace.component_log_likelihood_[t.component]);
    }
    double log_likelihood = minus_infinity;
    if (largest > minus_infinity) {
      double sum = 0;
      for (const MixtureTerm& t : h.mixture) {
        if (t.weight > 0) sum += t.weight * std::exp(workspace.component_log_likelihood_[t.component] - largest);
      }
      log_likelihood = largest + std::log(sum);
    }
    r.log_likelihood = log_likelihood;
    best = std::max(best, log_likelihood);
  }
  workspace.largest_log_likelihood_ = best;
}

void Identifier::ComputeConfidences(Workspace& workspace) const {
  auto& ranked = workspace.result_.ranked;
  double best = workspace.largest_log_likelihood_;
  // No sample of F explained by any cone: the closed form stands in for the likelihoods.
  const bool explained = best > -std::numeric_limits<double>::infinity();
  if (!explained) {
    const Wrench& g = workspace.reading_;
    const double norm = std::sqrt(g.dot(noise_weight_ * g));
    for (HypothesisResult& r : ranked) {
      SolveFit(workspace, r, false);
      const Component& c = components_[r.hypothesis];
      r.confidence = LogClosedFormLikelihood(*r.d_noise, r.dimension, c.solid_angle.fraction, norm);
      best = std::max(best, *r.confidence);
    }
  }
  for (HypothesisResult& r : ranked) r.confidence = std::exp((explained ? *r.log_likelihood : *r.confidence) - best);
}

void Identifier::IdentifySpecific(Workspace& workspace, const Wrench& g_hat_S) const {
  const Wrench g = sensor_.frame.ToC(g_hat_S);
  ComputeLogLikelihoods(workspace, g, Noise::kSensor);
  const double lp_tolerance = LpTolerance(g);
  auto& ranked = workspace.result_.ranked;
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    ranked[i].nominal_in_cone = Contains(hypotheses_[i], g, lp_tolerance);
    if (!options_.prune) SolveFit(workspace, ranked[i], false);
  }
  ComputeConfidences(workspace);
  double total = 0;
  for (HypothesisResult& r : ranked) total += *r.confidence;
  for (HypothesisResult& r : ranked) r.confidence = *r.confidence / total;
  const bool explained = workspace.largest_log_likelihood_ > -std::numeric_limits<double>::infinity();
  std::sort(ranked.begin(), ranked.end(), [](const HypothesisResult& a, const HypothesisResult& b) {
    if (*a.confidence != *b.confidence) return *a.confidence > *b.confidence;
    if (a.dimension != b.dimension) return a.dimension < b.dimension;
    return a.hypothesis < b.hypothesis;
  });
  HypothesisResult& first = ranked.front();
  SolveFit(workspace, first, false);
  bool any_fits = *first.fit >= options_.significance;
  for (std::size_t k = 1; !any_fits && k < ranked.size(); ++k) {
    SolveFit(workspace, ranked[k], true);
    any_fits = ranked[k].fit.has_value() && *ranked[k].fit >= options_.significance;
  }
  workspace.result_.identify_case =
      !(explained && any_fits) ? IdentifyCase::kNone
      : (*first.fit >= options_.significance && *first.confidence >= kDecisiveConfidence)
          ? IdentifyCase::kUnique
          : IdentifyCase::kSeveral;
}

bool Identifier::Fits(Workspace& workspace, std::size_t i) const {
  HypothesisResult& r = workspace.result_.ranked[workspace.rank_of_[i]];
  if (options_.method == IdentifyMethod::kPaper) return r.nominal_in_cone || r.box_feasible.value_or(false);
  SolveFit(workspace, r, true);
  return r.fit.has_value() && *r.fit >= options_.significance;
}

void Identifier::ListAlsoConsistent(Workspace& workspace) const {
  std::vector<std::size_t>& also = workspace.result_.also_consistent;
  also.clear();
  std::vector<HypothesisResult>& ranked = workspace.result_.ranked;
  for (std::size_t k = 0; k < ranked.size(); ++k) workspace.rank_of_[ranked[k].hypothesis] = k;
  for (std::size_t j : hypotheses_[ranked.front().hypothesis].containers) {
    if (Fits(workspace, j)) also.push_back(j);
  }
  std::sort(also.begin(), also.end(), [&](std::size_t a, std::size_t b) {
    return workspace.rank_of_[a] < workspace.rank_of_[b];
  });
}

void Identifier::RankFeatureSets(Workspace& workspace) const {
  // The paper method's shares of F are not exclusive: the largest stands for the set.
  const std::vector<HypothesisResult>& ranked = workspace.result_.ranked;
  internal::RankFeatureSets(
      ranked.size(), [&](std::size_t k) { return ranked[k].hypothesis; },
      [&](std::size_t h) { return feature_set_[h]; }, [&](std::size_t k) { return ranked[k].confidence; },
      [&](double set, double c) {
        return options_.method == IdentifyMethod::kSpecific ? internal::SumOfPosteriors(set, c) : std::max(set, c);
      },
      workspace.result_.feature_sets, workspace.feature_set_position_, workspace.feature_set_buffer_,
      workspace.sort_starts_);
}

const IdentifyResult& Identify(const Identifier& identifier, Workspace& workspace,
                               const Wrench& g_hat_S, std::uint64_t index) {
  identifier.CheckReading(g_hat_S);
  workspace.identified_by_ = nullptr;  // until the result is complete
  workspace.reading_S_ = g_hat_S;
  if (identifier.options_.method == IdentifyMethod::kPaper) {
    identifier.IdentifyPaper(workspace, g_hat_S, index);
  } else {
    identifier.IdentifySpecific(workspace, g_hat_S);
  }
  identifier.RankFeatureSets(workspace);
  identifier.ListAlsoConsistent(workspace);
  workspace.identified_by_ = &identifier;
  return workspace.result_;
}

}  // namespace cfid
