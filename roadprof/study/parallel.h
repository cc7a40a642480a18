#pragma once
// RunParallel lives in common (calibrate needs it below study); the study's
// code keeps its name.
#include "roadprof/common/parallel.h"

namespace roadprof::study {
using roadprof::RunParallel;
}  // namespace roadprof::study
