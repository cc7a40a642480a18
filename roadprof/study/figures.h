#pragma once
// The paper study's figures (the paper's Figs. 26-35 and more), drawn with
// gnuplot (plot/figure.h) into OUT/figures/.
#include <string>
#include <vector>

#include "roadprof/study/results.h"

namespace roadprof::study {

// Figures (PNG and SVG) per combination: zoomed time trace and PSDs against
// the ISO 8608 bands of the left-front wheel, training curves; and the
// trainer-comparison curves. Returns the file stems written (for the report).
std::vector<std::string> WriteFigures(const StudyResult& result, const std::string& out_dir);

}  // namespace roadprof::study
