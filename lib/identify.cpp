#include "cfid/identify.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "cfid/error.hpp"
#include "cfid/evidence.hpp"
#include "cfid/lp.hpp"

namespace cfid {
namespace {

// The largest Monte Carlo set accepted: 2^24 samples already take 800 MB of workspace.
constexpr int kMaxSamples = 1 << 24;

// Relative tolerance on the LP optima, which are in the units of the reading.
constexpr double kLpRelativeTolerance = 1e-9;

// A stable insertion sort: no allocation (std::stable_sort may allocate), and the lists are short.
template <typename Item, typename Less>
void StableSort(std::vector<Item>& items, Less less) {
  for (std::size_t i = 1; i < items.size(); ++i) {
    Item item = items[i];
    std::size_t j = i;
    for (; j > 0 && less(item, items[j - 1]); --j) items[j] = items[j - 1];
    items[j] = item;
  }
}

}  // namespace

std::string FeatureSetName(const std::string& formation_name) {
  return formation_name.substr(0, formation_name.rfind('@'));
}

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
  CFID_THROW_UNLESS(options.samples >= 1 && options.samples <= kMaxSamples,
                    "samples must be in [1, " + std::to_string(kMaxSamples) + "] (got " +
                        std::to_string(options.samples) + ")");
  if (!(options.significance > 0 && options.significance < 1)) {
    std::ostringstream out;
    out << "significance must be in (0, 1) (got " << options.significance << ")";
    throw Error(out.str());
  }
  CFID_THROW_UNLESS(library.size() + uncompiled.size() > 0, "there is no hypothesis to test");
  noise_weight_ = NoiseCovariance(sensor).inverse();
  noise_weight_ = (0.5 * (noise_weight_ + noise_weight_.transpose())).eval();
  CFID_THROW_UNLESS(noise_weight_.allFinite(),
                    "the sensor's noise covariance has no finite inverse (sigma or bounds out of range)");
  std::set<std::string> names;
  std::map<std::string, std::size_t> feature_sets;
  auto add = [&](const ContactFormation& formation, const CompiledFormation* compiled) {
    CFID_THROW_UNLESS(names.insert(formation.name()).second,
                      "duplicate hypothesis name '" + formation.name() + "'");
    SpanForm span = compiled != nullptr ? compiled->span : MakeSpanForm(formation);
    const FaceForm* face = compiled != nullptr ? &compiled->face : nullptr;
    WeightedCone cone(span, face, sensor.Q);
    WeightedCone noise_cone(span, face, noise_weight_);
    WeightedHull hull(span.generators, sensor.Q, face != nullptr ? face->dimension() : -1);
    BatchedFaceForm batched =
        face != nullptr ? BatchedFaceForm(*face, hull, sensor.box.half_widths(), options.tolerance) : BatchedFaceForm();
    const auto [set, is_new] = feature_sets.emplace(FeatureSetName(formation.name()), feature_sets.size());
    if (is_new) feature_set_names_.push_back(set->first);
    hypotheses_.push_back(Hypothesis{formation.name(), set->second, compiled != nullptr, std::move(span),
                                     std::move(cone), std::move(noise_cone), std::move(hull), std::move(batched)});
  };
  for (const CompiledFormation& f : library.formations()) add(f.formation, &f);
  for (const ContactFormation& f : uncompiled) add(f, nullptr);
}

Workspace::Workspace(const Identifier& identifier)
    : samples_(identifier.options().samples) {
  Eigen::Index max_generators = 0;
  Eigen::Index max_face_rows = 0;
  std::size_t max_scratch = 0;
  for (const Identifier::Hypothesis& h : identifier.hypotheses_) {
    max_generators = std::max(max_generators, h.cone.generator_count());
    max_face_rows = std::max(max_face_rows, h.cone.face_row_count());
    max_scratch = std::max(max_scratch, h.face.scratch_size());
  }
  scratch_.resize(max_scratch);
  distance_ = DistanceWorkspace(max_generators, max_face_rows);
  feature_set_position_.resize(identifier.feature_set_count());
  result_.ranked.resize(identifier.size());
  result_.feature_sets.resize(identifier.feature_set_count());
}

void Identifier::CheckReading(const Wrench& g_hat_S) const {
  static constexpr const char* kNames[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  for (int i = 0; i < 6; ++i) {
    CFID_THROW_UNLESS(std::isfinite(g_hat_S[i]),
                      std::string("reading component ") + kNames[i] + " is not finite");
  }
  const Wrench g = sensor_.frame.ToC(g_hat_S);
  for (int i = 0; i < 6; ++i) {
    if (!(std::abs(g[i]) <= kMaxReadingBoxes * sensor_.box.half_widths()[i])) {
      std::ostringstream out;
      out << "reading component " << kNames[i] << " is out of range (" << g[i] << " in C, more than "
          << kMaxReadingBoxes << " error-box half widths of " << sensor_.box.half_widths()[i] << ")";
      throw Error(out.str());
    }
  }
}

double Identifier::LpTolerance(const Wrench& g) const {
  return kLpRelativeTolerance * (g.cwiseAbs().maxCoeff() + sensor_.box.half_widths().maxCoeff());
}

bool Identifier::Contains(const Hypothesis& h, const Wrench& x, double lp_tolerance) const {
  if (h.compiled) return h.face.Contains(x);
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
  StableSort(ranked, [](const HypothesisResult& a, const HypothesisResult& b) {
    return a.nominal_in_cone && !b.nominal_in_cone;
  });

  if (inside == 1) {
    workspace.result_.identify_case = IdentifyCase::kUnique;
  } else if (inside == 0) {
    workspace.result_.identify_case = IdentifyCase::kNone;
    for (HypothesisResult& r : ranked) {
      const Identifier::Hypothesis& h = hypotheses_[r.hypothesis];
      r.d_min = h.cone.Distance(g, workspace.distance_);
      if (h.compiled) {
        // The face form's least-distance program decides box feasibility too (it is infeasible
        // exactly when the box misses the cone), 100 times faster than cddlib's LP here.
        r.d_min_box = h.cone.FaceDistance(g, &sensor_.box, workspace.distance_);
        r.box_feasible = r.d_min_box.has_value();
      } else {
        r.box_feasible = LpBoxFeasible(h.span, sensor_.box, g, lp_tolerance);
      }
    }
    StableSort(ranked, [](const HypothesisResult& a, const HypothesisResult& b) {
      if (*a.box_feasible != *b.box_feasible) return *a.box_feasible;
      return *a.d_min < *b.d_min;
    });
  } else {
    workspace.result_.identify_case = IdentifyCase::kSeveral;
    MonteCarloSet& F = workspace.samples_;
    F.Draw(sensor_, g_hat_S, options_.samples, ReadingSeed(options_.seed, index));
    for (std::size_t k = 0; k < inside; ++k) {
      const Identifier::Hypothesis& h = hypotheses_[ranked[k].hypothesis];
      Eigen::Index count = 0;
      if (h.compiled) {
        count = h.face.CountContained(F, Wrench::Zero(), workspace.scratch_);
      } else {
        for (Eigen::Index s = 0; s < F.size(); ++s) count += contains(h, F.sample(s));
      }
      ranked[k].confidence = static_cast<double>(count) / static_cast<double>(F.size());
    }
    StableSort(ranked, [](const HypothesisResult& a, const HypothesisResult& b) {
      if (a.nominal_in_cone != b.nominal_in_cone) return a.nominal_in_cone;
      return a.nominal_in_cone && *a.confidence > *b.confidence;
    });
  }
}

void Identifier::IdentifySpecific(Workspace& workspace, const Wrench& g_hat_S) const {
  const Wrench g = sensor_.frame.ToC(g_hat_S);
  const double lp_tolerance = LpTolerance(g);
  const double penalty = DimensionPenalty(std::sqrt(g.dot(noise_weight_ * g)));
  auto& ranked = workspace.result_.ranked;
  double best_log_evidence = -std::numeric_limits<double>::infinity();
  bool any_fits = false;
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    const Hypothesis& h = hypotheses_[i];
    HypothesisResult& r = ranked[i];
    r = HypothesisResult{};
    r.hypothesis = i;
    r.dimension = h.hull.dimension();
    r.nominal_in_cone = Contains(h, g, lp_tolerance);
    const double d = h.noise_cone.Distance(g, workspace.distance_);
    r.d_noise = d;
    r.fit = ChiSquareUpperTail(ResidualDegreesOfFreedom(r.dimension), d * d);
    any_fits = any_fits || *r.fit >= options_.significance;
    // confidence holds the log evidence until it is normalised below
    r.confidence = LogEvidence(d, r.dimension, penalty);
    best_log_evidence = std::max(best_log_evidence, *r.confidence);
  }
  double total = 0;
  for (HypothesisResult& r : ranked) {
    r.confidence = std::exp(*r.confidence - best_log_evidence);
    total += *r.confidence;
  }
  for (HypothesisResult& r : ranked) r.confidence = *r.confidence / total;
  StableSort(ranked, [](const HypothesisResult& a, const HypothesisResult& b) {
    if (*a.confidence != *b.confidence) return *a.confidence > *b.confidence;
    if (a.dimension != b.dimension) return a.dimension < b.dimension;
    return *a.d_noise < *b.d_noise;
  });
  const HypothesisResult& best = ranked.front();
  workspace.result_.identify_case =
      !any_fits ? IdentifyCase::kNone
      : (*best.fit >= options_.significance && *best.confidence >= kDecisiveConfidence)
          ? IdentifyCase::kUnique
          : IdentifyCase::kSeveral;
}

void Identifier::RankFeatureSets(Workspace& workspace) const {
  // Sets in the order of their best formation, then a stable sort by summed confidence.
  std::vector<FeatureSetResult>& sets = workspace.result_.feature_sets;
  std::vector<std::size_t>& position = workspace.feature_set_position_;
  std::fill(position.begin(), position.end(), sets.size());  // not seen yet
  std::size_t seen = 0;
  for (const HypothesisResult& r : workspace.result_.ranked) {
    const std::size_t k = hypotheses_[r.hypothesis].feature_set;
    if (position[k] == sets.size()) {
      position[k] = seen;
      sets[seen++] = FeatureSetResult{k, std::nullopt};
    }
    if (r.confidence.has_value()) {
      std::optional<double>& sum = sets[position[k]].confidence;
      sum = sum.value_or(0.0) + *r.confidence;
    }
  }
  StableSort(sets, [](const FeatureSetResult& a, const FeatureSetResult& b) {
    return a.confidence.value_or(-1.0) > b.confidence.value_or(-1.0);
  });
}

const IdentifyResult& Identify(const Identifier& identifier, Workspace& workspace,
                               const Wrench& g_hat_S, std::uint64_t index) {
  identifier.CheckReading(g_hat_S);
  if (identifier.options_.method == IdentifyMethod::kPaper) {
    identifier.IdentifyPaper(workspace, g_hat_S, index);
  } else {
    identifier.IdentifySpecific(workspace, g_hat_S);
  }
  identifier.RankFeatureSets(workspace);
  return workspace.result_;
}

}  // namespace cfid
