#pragma once
/// @file
/// The whole public API of cfid, for programs that would rather include one header: the model
/// (wrenches, contacts, cones, the error box), the offline geometry and compile, the online
/// identification and tracking, the file formats, and the evaluation. Each header below also
/// stands alone.

// Each layer uses only the layers above it here (docs/design.md, "Layout").
#include "cfid/common/error.hpp"

// The model: wrenches and frames, contacts and their friction pyramids, cones, the error box,
// polyhedral bodies.
#include "cfid/model/cone.hpp"
#include "cfid/model/contact.hpp"
#include "cfid/model/error_box.hpp"
#include "cfid/model/polyhedron.hpp"
#include "cfid/model/wrench.hpp"

// The file formats: the sensor model, the scene, the hypotheses, the readings.
#include "cfid/io/hypotheses.hpp"
#include "cfid/io/readings.hpp"
#include "cfid/io/scene.hpp"
#include "cfid/io/sensor.hpp"

// Offline: the hypothesis phase, span form to face form, nesting, neighbours, the library.
#include "cfid/offline/cdd_format.hpp"
#include "cfid/offline/double_description.hpp"
#include "cfid/offline/hypothesize.hpp"
#include "cfid/offline/library.hpp"
#include "cfid/offline/neighbours.hpp"
#include "cfid/offline/nesting.hpp"

// Online: distances, LP tests, the Monte Carlo set, membership, the identifier, the tracker.
#include "cfid/online/distance.hpp"
#include "cfid/online/evidence.hpp"
#include "cfid/online/identify.hpp"
#include "cfid/online/lp.hpp"
#include "cfid/online/membership.hpp"
#include "cfid/online/monte_carlo.hpp"
#include "cfid/online/nnls.hpp"
#include "cfid/online/solid_angle.hpp"
#include "cfid/online/tracker.hpp"

// The evaluation: simulated readings of known formations, and their scores.
#include "cfid/evaluation/evaluate.hpp"
#include "cfid/evaluation/simulate.hpp"
