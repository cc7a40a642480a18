#pragma once
// The speed of a run at its rows: what an estimator that works in distance
// or with the speed as an input needs from a run file (simulate.h, Run).
#include <string>

#include "roadprof/common/types.h"
#include "roadprof/vehicle/simulate.h"

namespace roadprof::vehicle {

// Speed per run row: the run's speed_m_per_s column when it has one, else
// central differences of x_m over t_s (x = integral of v dt, so exact to
// the sampling). Throws InputError (naming `source`) when the run has
// neither, or a speed <= 0.
Vec RunSpeed(const Run& run, const std::string& source);

}  // namespace roadprof::vehicle
