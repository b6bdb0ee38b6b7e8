// The Python module `cfid` (pybind11): the C++ API's objects and calls, with NumPy arrays for
// wrenches. Records are the command line's (app/records.hpp) parsed, so both give the same
// fields; batch calls release the GIL; every cfid::Error is raised as cfid.Error with the
// command line's one-line message.

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "cfid/common/error.hpp"
#include "cfid/evaluation/evaluate.hpp"
#include "cfid/evaluation/simulate.hpp"
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/io/sensor.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/tracker.hpp"
#include "records.hpp"

namespace py = pybind11;

namespace cfid::python {
namespace {

using Readings = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The rows of an (n, 6) array, or of one 6-vector as n = 1, as wrenches.
std::vector<Wrench> ToWrenches(const Readings& readings, const char* what) {
  const bool one = readings.ndim() == 1;
  CFID_THROW_UNLESS((one && readings.shape(0) == 6) || (readings.ndim() == 2 && readings.shape(1) == 6),
                    std::string(what) + ": expected an array of shape (n, 6) or (6,)");
  const py::ssize_t n = one ? 1 : readings.shape(0);
  const double* data = readings.data();
  std::vector<Wrench> out(static_cast<std::size_t>(n));
  for (py::ssize_t k = 0; k < n; ++k) {
    for (int i = 0; i < 6; ++i) out[static_cast<std::size_t>(k)][i] = data[k * 6 + i];
  }
  return out;
}

// Wrenches as an (n, 6) array.
py::array_t<double> ToArray(const std::vector<Wrench>& wrenches) {
  py::array_t<double> out({static_cast<py::ssize_t>(wrenches.size()), py::ssize_t{6}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < wrenches.size(); ++k) {
    for (int i = 0; i < 6; ++i) view(static_cast<py::ssize_t>(k), i) = wrenches[k][i];
  }
  return out;
}

// Checks every reading before any is answered, naming the first bad one, as the command does;
// `checker` is the Identifier, or the Tracker that will take the readings.
template <typename Checker>
void CheckReadings(const Checker& checker, const std::vector<Wrench>& readings) {
  for (std::size_t i = 0; i < readings.size(); ++i) {
    try {
      checker.CheckReading(readings[i]);
    } catch (const Error& e) {
      throw Error("reading " + std::to_string(i) + ": " + e.what());
    }
  }
}

// Records (JSON Lines without the newline) as Python dicts.
py::list ParseRecords(const std::vector<std::string>& lines) {
  const py::object loads = py::module_::import("json").attr("loads");
  py::list out;
  for (const std::string& line : lines) out.append(loads(line));
  return out;
}

IdentifyOptions MakeIdentifyOptions(const std::string& method, int samples, std::uint64_t seed, double tolerance,
                                    double significance, bool prune) {
  IdentifyOptions options;
  options.method = ParseIdentifyMethod(method);
  options.samples = samples;
  options.seed = seed;
  options.tolerance = tolerance;
  options.significance = significance;
  options.prune = prune;
  return options;
}

// An Identifier, and the names of its hypotheses for Python.
struct PyIdentifier {
  PyIdentifier(const Library& library, const SensorModel& sensor, const IdentifyOptions& options,
               const std::vector<ContactFormation>& uncompiled)
      : identifier(library, uncompiled, sensor, options) {}
  Identifier identifier;

  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < identifier.size(); ++i) names.push_back(identifier.name(i));
    return names;
  }
};

// One stream's tracker, over an identifier that the Python object keeps alive. A Tracker is one
// stream's state: its calls (some with the GIL released) take `busy`, and a second thread calling
// meanwhile gets an error instead of a data race.
struct PyTracker {
  PyTracker(const PyIdentifier& owner, const TrackOptions& options)
      : identifier(owner.identifier),
        tracker(identifier, options) {}
  const Identifier& identifier;
  Tracker tracker;
  std::mutex busy;
};

// Holds a tracker's `busy` for one call.
class TrackerCall {
 public:
  explicit TrackerCall(PyTracker& t) : lock_(t.busy, std::try_to_lock) {
    CFID_THROW_UNLESS(lock_.owns_lock(), "Tracker: in use by another thread (a tracker follows one stream)");
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

// An unranked answer (TrackOptions::rank = false), copied out of the tracker so that a batch can
// run without the GIL; as a Python dict it has the posterior as an array in `names` order instead
// of the ranked lists of a record, whose JSON costs more than the identification for hundreds of
// formations.
struct UnrankedAnswer {
  explicit UnrankedAnswer(const TrackResult& tracked)
      : index(tracked.index),
        identify_case(tracked.identify_case),
        best(tracked.best),
        confidence(tracked.confidence),
        single_case(tracked.single->identify_case),
        single_best(tracked.single->ranked.front().hypothesis),
        single_confidence(tracked.single->ranked.front().confidence) {}

  py::dict ToDict(const Identifier& identifier) const {
    py::dict d;
    d["index"] = index;
    d["case"] = to_string(identify_case);
    d["best"] = identifier.name(best);
    d["confidence"] = confidence;
    d["single_case"] = to_string(single_case);
    d["single_best"] = identifier.name(single_best);
    d["single_confidence"] = single_confidence.has_value() ? py::object(py::float_(*single_confidence)) : py::none();
    return d;
  }

  std::size_t index;
  IdentifyCase identify_case;
  std::size_t best;
  Eigen::VectorXd confidence;
  IdentifyCase single_case;
  std::size_t single_best;
  std::optional<double> single_confidence;
};

// A ranked tracker's answer is the record `cfid identify --track` writes; an unranked one's the
// dict above.
py::object OneRecord(const Identifier& identifier, const TrackResult* tracked, int top) {
  if (tracked == nullptr) return py::none();
  if (tracked->ranked.empty()) return UnrankedAnswer(*tracked).ToDict(identifier);
  return py::module_::import("json").attr("loads")(app::TrackRecord(identifier, *tracked, top));
}

py::dict ScoresDict(const Scores& s) {
  py::dict d;
  d["readings"] = s.readings;
  d["correct"] = s.correct;
  d["accuracy"] = s.accuracy();
  d["unique"] = s.unique;
  d["unique_precision"] = s.unique_precision();
  d["expected_calibration_error"] = s.expected_calibration_error;
  d["log_loss"] = s.log_loss;
  py::list bins;
  for (const CalibrationBin& b : s.bins) {
    py::dict bin;
    bin["min"] = b.min;
    bin["max"] = b.max;
    bin["readings"] = b.readings;
    bin["correct"] = b.correct;
    bin["confidence_sum"] = b.confidence_sum;
    bins.append(bin);
  }
  d["bins"] = bins;
  return d;
}

py::dict LevelDict(const LevelScores& level) {
  py::dict d;
  d["all"] = ScoresDict(level.all);
  d["unambiguous"] = ScoresDict(level.unambiguous);
  return d;
}

// A confidence or NaN.
double OrNan(const std::optional<double>& value) { return value.value_or(std::nan("")); }

}  // namespace
}  // namespace cfid::python

PYBIND11_MODULE(cfid, m) {
  using namespace cfid;
  using namespace cfid::python;
  m.doc() =
      "cfid: which contact formation a robot is in, from its wrist force/torque readings "
      "(Farahat, Graves, Trinkle). Compile hypotheses once (exact face forms), then identify "
      "readings against them, one at a time or as a tracked stream.";
  py::register_exception<Error>(m, "Error");

  py::class_<Contact>(m, "Contact", "A point contact with friction, in frame C.")
      .def_property_readonly("type", [](const Contact& c) { return std::string(to_string(c.type)); })
      .def_readonly("point", &Contact::point)
      .def_readonly("normal", &Contact::normal, "Unit normal, into W.")
      .def_readonly("mu", &Contact::mu)
      .def_readonly("pyramid_sides", &Contact::pyramid_sides)
      .def_readonly("tangent", &Contact::tangent);

  py::class_<ContactFormation>(m, "ContactFormation", "A hypothesis: a named set of contacts.")
      .def_property_readonly("name", &ContactFormation::name)
      .def_property_readonly("label", &ContactFormation::label, "The short label ('' when none).")
      .def_property_readonly("contacts", &ContactFormation::contacts)
      .def("__repr__", [](const ContactFormation& f) {
        return "<cfid.ContactFormation '" + f.name() + "', " + std::to_string(f.contacts().size()) + " contacts>";
      });

  m.def("load_hypotheses", &LoadHypotheses, py::arg("path"),
        "Reads a cfid-hypotheses/1 file: a list of ContactFormation.");

  py::class_<SensorModel>(m, "SensorModel", "Where the sensor sits relative to C and how wrong it reads.")
      .def_property_readonly("half_widths", [](const SensorModel& s) { return Wrench(s.box.half_widths()); },
                             "The error box's half widths in C.")
      .def_property_readonly("gaussian", [](const SensorModel& s) { return s.sigma.has_value(); });
  m.def("load_sensor", &LoadSensorModel, py::arg("path"), "Reads a cfid-sensor/1 file.");

  py::class_<Library>(m, "Library", "Compiled hypotheses: exact face forms, nesting, neighbour graph.")
      .def_static("load", &Library::Load, py::arg("path"), "Reads a library file (checked).")
      .def("save", &Library::Save, py::arg("path"), "Writes the library file atomically.")
      .def_property_readonly("names",
                             [](const Library& l) {
                               std::vector<std::string> names;
                               for (const CompiledFormation& f : l.formations()) names.push_back(f.formation.name());
                               return names;
                             })
      .def_property_readonly("hypotheses",
                             [](const Library& l) {
                               std::vector<ContactFormation> out;
                               for (const CompiledFormation& f : l.formations()) out.push_back(f.formation);
                               return out;
                             })
      .def_property_readonly("dimensions",
                             [](const Library& l) {
                               std::vector<int> out;
                               for (const CompiledFormation& f : l.formations()) out.push_back(f.face.dimension());
                               return out;
                             })
      .def("__len__", &Library::size);

  m.def(
      "compile_library",
      [](const std::vector<ContactFormation>& hypotheses, const std::string& arithmetic, double dominant_share) {
        CompileOptions options;
        CFID_THROW_UNLESS(arithmetic == "exact" || arithmetic == "floating",
                          "arithmetic: '" + arithmetic + "' is neither exact nor floating");
        options.arithmetic = arithmetic == "exact" ? Arithmetic::kExact : Arithmetic::kFloating;
        options.dominant_share = dominant_share;
        py::gil_scoped_release release;
        return CompileLibrary(hypotheses, options);
      },
      py::arg("hypotheses"), py::arg("arithmetic") = "exact", py::arg("dominant_share") = kDefaultDominantShare,
      "Span form to face form for every hypothesis (cfid compile, one process): a Library.");

  py::class_<PyIdentifier>(m, "Identifier",
                           "Hypotheses prepared for one sensor and one set of options; immutable, so "
                           "threads may share one.")
      .def(py::init([](const Library& library, const SensorModel& sensor, const std::string& method, int samples,
                       std::uint64_t seed, double tolerance, double significance, bool prune,
                       const std::vector<ContactFormation>& uncompiled) {
             const IdentifyOptions options = MakeIdentifyOptions(method, samples, seed, tolerance, significance, prune);
             py::gil_scoped_release release;
             return std::make_unique<PyIdentifier>(library, sensor, options, uncompiled);
           }),
           py::arg("library"), py::arg("sensor"), py::arg("method") = "specific", py::arg("samples") = 0,
           py::arg("seed") = IdentifyOptions().seed, py::arg("tolerance") = kDefaultTolerance,
           py::arg("significance") = kDefaultSignificance, py::arg("prune") = true,
           py::arg("uncompiled") = std::vector<ContactFormation>(),
           "method 'specific' (default) or 'paper'; samples 0 takes the method's default; uncompiled: "
           "hypotheses without a face form, tested by LP.")
      .def_property_readonly("names", &PyIdentifier::Names, "The hypotheses, in the library's order.")
      .def_property_readonly(
          "labels",
          [](const PyIdentifier& p) {
            std::vector<std::string> labels;
            for (std::size_t i = 0; i < p.identifier.size(); ++i) labels.push_back(p.identifier.label(i));
            return labels;
          },
          "Their short labels, in the same order ('' for a formation without one).")
      .def("__len__", [](const PyIdentifier& p) { return p.identifier.size(); })
      .def(
          "identify",
          [](const PyIdentifier& p, const Readings& readings, int top) {
            CFID_THROW_UNLESS(top >= 0, "top: must be >= 0");
            const std::vector<Wrench> wrenches = ToWrenches(readings, "readings");
            std::vector<std::string> lines;
            {
              py::gil_scoped_release release;
              CheckReadings(p.identifier, wrenches);
              Workspace workspace(p.identifier);
              for (std::size_t i = 0; i < wrenches.size(); ++i) {
                lines.push_back(app::ResultRecord(p.identifier, Identify(p.identifier, workspace, wrenches[i], i), i, top));
              }
            }
            return ParseRecords(lines);
          },
          py::arg("readings"), py::arg("top") = 0,
          "Identifies sensor-frame readings, an (n, 6) array (or one 6-vector), reading i with the "
          "seed's stream i as `cfid identify --input` does: a list of records with the fields of its "
          "JSON lines. top > 0 lists only the top best hypotheses.")
      .def(
          "confidences",
          [](const PyIdentifier& p, const Readings& readings) {
            const std::vector<Wrench> wrenches = ToWrenches(readings, "readings");
            const auto n = static_cast<py::ssize_t>(wrenches.size());
            py::array_t<double> out({n, static_cast<py::ssize_t>(p.identifier.size())});
            double* data = out.mutable_data();
            const std::size_t columns = p.identifier.size();
            {
              py::gil_scoped_release release;
              CheckReadings(p.identifier, wrenches);
              Workspace workspace(p.identifier);
              for (std::size_t i = 0; i < wrenches.size(); ++i) {
                for (const HypothesisResult& h : Identify(p.identifier, workspace, wrenches[i], i).ranked) {
                  data[i * columns + h.hypothesis] = OrNan(h.confidence);
                }
              }
            }
            return out;
          },
          py::arg("readings"),
          "Per reading, every hypothesis's confidence in `names` order: an (n, hypotheses) array "
          "(NaN where the case gives none, as the paper method's unique and none cases).");

  py::class_<PyTracker>(m, "Tracker",
                        "A hidden Markov model over an Identifier's formations, fed one reading at a time "
                        "(method specific). One per stream.")
      .def(py::init([](const PyIdentifier& identifier, double switch_rate, double jump_share,
                       double outlier_probability, int lag, bool rank, int window) {
             TrackOptions options;
             options.switch_rate = switch_rate;
             options.jump_share = jump_share;
             options.outlier_probability = outlier_probability;
             options.lag = lag;
             options.rank = rank;
             options.window = window;
             CheckTrackOptions(options);
             return std::make_unique<PyTracker>(identifier, options);
           }),
           py::arg("identifier"), py::arg("switch_rate") = kDefaultSwitchRate,
           py::arg("jump_share") = kDefaultJumpShare, py::arg("outlier_probability") = kDefaultOutlierProbability,
           py::arg("lag") = 0, py::arg("rank") = true, py::arg("window") = 1, py::keep_alive<1, 2>(),
           "rank=False answers with a dict of index, case, best, confidence (the posterior, in the "
           "identifier's `names` order), single_case, single_best and single_confidence, without "
           "ranking the formations (TrackOptions::rank): for hundreds of formations at sensor rate. "
           "window=W emits the likelihood of the mean of the last W readings (`--window`).")
      .def(
          "reset",
          [](PyTracker& t) {
            const TrackerCall call(t);
            t.tracker.Reset();
          },
          "Starts a new sequence.")
      .def(
          "update",
          [](PyTracker& t, const Readings& reading) {
            const TrackerCall call(t);
            const std::vector<Wrench> wrenches = ToWrenches(reading, "reading");
            CFID_THROW_UNLESS(wrenches.size() == 1, "reading: expected one reading of 6 components");
            return OneRecord(t.identifier, t.tracker.Update(wrenches.front()), 0);
          },
          py::arg("reading"),
          "The next reading: the record of reading t - lag (the fields of `cfid identify --track`; "
          "with rank=False, the dict described at Tracker), or None while the lag fills.")
      .def(
          "flush",
          [](PyTracker& t) {
            const TrackerCall call(t);
            return OneRecord(t.identifier, t.tracker.Flush(), 0);
          },
          "At the end of a sequence: the next record the lag still holds, or None.")
      .def(
          "track",
          [](PyTracker& t, const Readings& readings) {
            const TrackerCall call(t);
            const std::vector<Wrench> wrenches = ToWrenches(readings, "readings");
            const Identifier& identifier = t.identifier;
            if (!t.tracker.options().rank) {
              std::vector<UnrankedAnswer> answers;
              {
                py::gil_scoped_release release;
                CheckReadings(t.tracker, wrenches);
                for (const Wrench& w : wrenches) {
                  if (const TrackResult* r = t.tracker.Update(w)) answers.emplace_back(*r);
                }
                while (const TrackResult* r = t.tracker.Flush()) answers.emplace_back(*r);
              }
              py::list records;
              for (const UnrankedAnswer& a : answers) records.append(a.ToDict(identifier));
              return records;
            }
            std::vector<std::string> lines;
            {
              py::gil_scoped_release release;
              CheckReadings(t.tracker, wrenches);
              for (const Wrench& w : wrenches) {
                if (const TrackResult* r = t.tracker.Update(w)) lines.push_back(app::TrackRecord(identifier, *r, 0));
              }
              while (const TrackResult* r = t.tracker.Flush()) lines.push_back(app::TrackRecord(identifier, *r, 0));
            }
            return ParseRecords(lines);
          },
          py::arg("readings"),
          "The readings (n, 6) as the continuation of the tracker's sequence, then its end: a record "
          "per reading, the lag's included; after reset() (or on a new Tracker) the records `cfid "
          "identify --input FILE --track` writes (with rank=False, the dicts of update()).")
      .def_property_readonly(
          "filtered",
          [](PyTracker& t) {
            const TrackerCall call(t);
            return Eigen::VectorXd(t.tracker.filtered());
          },
          "P(formation at t | readings 0..t) after the last update.");

  m.def(
      "simulate",
      [](const std::vector<ContactFormation>& formations, const SensorModel& sensor, int trials, std::uint64_t seed) {
        SimulationOptions options;
        options.trials = trials;
        options.seed = seed;
        std::vector<SimulatedReading> simulated;
        {
          py::gil_scoped_release release;
          simulated = Simulate(formations, sensor, options);
        }
        std::vector<Wrench> readings, noise_free;
        std::vector<std::size_t> truth;
        for (const SimulatedReading& r : simulated) {
          readings.push_back(r.reading_S);
          noise_free.push_back(r.noise_free_S);
          truth.push_back(r.formation);
        }
        py::dict out;
        out["readings"] = ToArray(readings);
        out["noise_free"] = ToArray(noise_free);
        out["formation"] = py::array_t<std::size_t>(static_cast<py::ssize_t>(truth.size()), truth.data());
        return out;
      },
      py::arg("formations"), py::arg("sensor"), py::arg("trials") = SimulationOptions().trials,
      py::arg("seed") = SimulationOptions().seed,
      "Simulated readings of known formations (cfid simulate): a dict of `readings` and "
      "`noise_free` (sensor frame, (n, 6)) and `formation` (the true index of each).");

  m.def(
      "evaluate",
      [](const Library& library, const SensorModel& sensor, const Readings& readings,
         const std::vector<std::string>& truth, std::optional<Readings> noise_free, const std::string& method,
         int samples, std::uint64_t seed) {
        const std::vector<Wrench> wrenches = ToWrenches(readings, "readings");
        std::vector<TruthRecord> records;
        for (const std::string& name : truth) records.push_back({name, std::nullopt});
        if (noise_free.has_value()) {
          const std::vector<Wrench> free = ToWrenches(*noise_free, "noise_free");
          CFID_THROW_UNLESS(free.size() == records.size(), "noise_free: one wrench per truth name");
          for (std::size_t k = 0; k < free.size(); ++k) records[k].noise_free_S = free[k];
        }
        EvaluationOptions options;
        options.identify.method = ParseIdentifyMethod(method);
        options.identify.samples = samples;
        options.identify.seed = seed;
        Evaluation e;
        {
          py::gil_scoped_release release;
          e = Evaluate(library, sensor, wrenches, records, options);
        }
        py::dict out;
        out["names"] = e.names;
        out["labels"] = e.labels;
        out["confusion"] = e.confusion;
        out["predicted"] = e.predicted;
        std::vector<double> confidence, true_confidence;
        for (const auto& c : e.confidence) confidence.push_back(OrNan(c));
        for (const auto& c : e.true_confidence) true_confidence.push_back(OrNan(c));
        out["confidence"] = confidence;
        out["true_confidence"] = true_confidence;
        std::vector<std::string> cases;
        for (IdentifyCase c : e.cases) cases.emplace_back(to_string(c));
        out["cases"] = cases;
        out["pose"] = LevelDict(e.pose);
        out["formation"] = LevelDict(e.formation);
        return out;
      },
      py::arg("library"), py::arg("sensor"), py::arg("readings"), py::arg("truth"), py::arg("noise_free") = py::none(),
      py::arg("method") = "specific", py::arg("samples") = 0, py::arg("seed") = IdentifyOptions().seed,
      "Identifies every reading and scores it against the true formations' names (cfid evaluate): "
      "the confusion matrix (true x predicted, library order), per reading the answer and its "
      "confidence, and the scores (accuracy, unique precision, calibration bins, ECE, log loss) at "
      "the pose level and the feature-set level, over all readings and the unambiguous ones (with "
      "noise_free).");

  m.def(
      "hypothesize",
      [](const std::string& scene_path, std::optional<int> resolution, std::optional<int> translation_samples,
         std::size_t max_hypotheses) {
        CFID_THROW_UNLESS(max_hypotheses >= 1 && max_hypotheses <= (std::size_t{1} << 32),
                          "max_hypotheses: must be from 1 to 2^32");
        Scene scene = LoadScene(scene_path);
        if (resolution) {
          CFID_THROW_UNLESS(*resolution >= 1 && *resolution <= kMaxResolution && *resolution % 2 == 1,
                            "resolution: must be odd, from 1 to " + std::to_string(kMaxResolution));
          scene.resolution.rotation_levels = *resolution;
        }
        if (translation_samples) {
          CFID_THROW_UNLESS(*translation_samples >= 1 && *translation_samples <= kMaxResolution,
                            "translation_samples: must be from 1 to " + std::to_string(kMaxResolution));
          scene.resolution.translation_samples = *translation_samples;
        }
        HypothesisSet set;
        {
          py::gil_scoped_release release;
          try {
            set = Hypothesize(scene, max_hypotheses);
          } catch (const Error& e) {
            throw Error(scene_path + ": " + e.what());
          }
        }
        std::vector<ContactFormation> out;
        for (const GeneratedFormation& f : set.formations) out.push_back(f.formation);
        return out;
      },
      py::arg("scene"), py::arg("resolution") = py::none(), py::arg("translation_samples") = py::none(),
      py::arg("max_hypotheses") = kDefaultMaxHypotheses,
      "The hypothesis phase (cfid hypothesize): the contact formations a cfid-scene/1 file's pose "
      "uncertainty allows, as a list of ContactFormation.");
}
