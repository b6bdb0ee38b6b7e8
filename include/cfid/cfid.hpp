#pragma once
/// @file
/// The whole public API of cfid, for programs that would rather include one header: the model
/// (wrenches, contacts, cones, the error box), the offline geometry and compile, the online
/// identification and tracking, the file formats, and the evaluation. Each header below also
/// stands alone.

#include "cfid/cdd_format.hpp"
#include "cfid/cone.hpp"
#include "cfid/contact.hpp"
#include "cfid/distance.hpp"
#include "cfid/double_description.hpp"
#include "cfid/error.hpp"
#include "cfid/error_box.hpp"
#include "cfid/evaluate.hpp"
#include "cfid/evidence.hpp"
#include "cfid/hypotheses.hpp"
#include "cfid/hypothesize.hpp"
#include "cfid/identify.hpp"
#include "cfid/library.hpp"
#include "cfid/lp.hpp"
#include "cfid/membership.hpp"
#include "cfid/monte_carlo.hpp"
#include "cfid/neighbours.hpp"
#include "cfid/nesting.hpp"
#include "cfid/nnls.hpp"
#include "cfid/polyhedron.hpp"
#include "cfid/readings.hpp"
#include "cfid/scene.hpp"
#include "cfid/sensor.hpp"
#include "cfid/simulate.hpp"
#include "cfid/solid_angle.hpp"
#include "cfid/tracker.hpp"
#include "cfid/wrench.hpp"
