// roadprof estimate: road profiles from accelerations alone with a trained
// NARX network, closed loop (its own past estimates fed back).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/roadprof/command.h"
#include "roadprof/common/channels.h"
#include "roadprof/common/error.h"
#include "roadprof/io/csv.h"
#include "roadprof/nn/delays.h"
#include "roadprof/nn/model_file.h"
#include "roadprof/nn/narx.h"
#include "roadprof/nn/run_data.h"
#include "roadprof/study/run_identity.h"

namespace {

using namespace roadprof;

struct EstimateArgs {
  std::string model, data, out;
  bool open_loop = false;
};

void Run(const EstimateArgs& a) {
  const nn::NarxModel model = nn::LoadNarx(a.model);
  const nn::RunData d = nn::ReadRunFile(a.data, model.input_channels, model.output_channels,
                                        /*require_outputs=*/a.open_loop);
  if (std::abs(d.sample_rate_hz - model.sample_rate_hz) > 1e-6 * model.sample_rate_hz)
    throw InputError({a.data, d.header_line + 1, std::string(kTimeColumn)},
                     "sample rate " + std::to_string(d.sample_rate_hz) + " Hz differs from the " +
                         std::to_string(model.sample_rate_hz) + " Hz the model " + a.model +
                         " was trained at; resample the data");
  const long need = model.history() + model.lookahead() + 1;
  if (d.rows() < need)
    throw InputError({a.data, d.header_line, ""},
                     std::to_string(d.rows()) + " rows are too few for the model's delays (input " +
                         nn::FormatDelays(model.input_delays) + ", feedback " +
                         nn::FormatDelays(model.feedback_delays) + "): need at least " +
                         std::to_string(need));
  const Mat y = a.open_loop ? nn::RunOpenLoop(model, d.inputs, d.outputs)
                            : nn::EstimateClosedLoop(model, d.inputs);
  std::vector<std::string> names = {std::string(kTimeColumn)};
  const bool has_x = d.x_m.size() > 0;
  if (has_x) names.emplace_back(kDistanceColumn);
  for (const auto& c : model.output_channels) names.push_back(c);
  Mat cols(d.rows(), static_cast<long>(names.size()));
  cols.col(0) = d.t_s;
  if (has_x) cols.col(1) = d.x_m;
  cols.rightCols(y.cols()) = y;
  std::vector<std::string> comments = {
      "roadprof estimate: model " + a.model + ", data " + a.data,
      a.open_loop
          ? "OPEN LOOP DIAGNOSTIC: the TRUE road_* columns of the data were fed back; this is "
            "not an estimate from accelerations alone"
          : "closed loop: estimated from the accelerations alone (own estimates fed back)",
      "start-up: the first " + std::to_string(model.history()) +
          " rows use held first inputs and zero-scaled past outputs (transient)"};
  // The run's identity, which `evaluate` checks against the truth it is given.
  study::RunIdentity id;
  id.channels = model.input_channels;
  id.rows = d.rows();
  id.hash = study::HashColumns(d.inputs);
  comments.push_back(study::RunIdentityComment(id));
  if (model.lookahead() > 0)
    comments.push_back("look-ahead " + std::to_string(model.lookahead()) +
                       " samples: the last rows hold the final input");
  io::WriteCsv(a.out, names, cols, comments);
  std::printf("%s %ld samples (%s) -> %s\n",
              a.open_loop ? "open-loop diagnostic over" : "estimated", d.rows(), a.data.c_str(),
              a.out.c_str());
}

void Setup(CLI::App& app) {
  auto a = std::make_shared<EstimateArgs>();
  app.add_option("--model", a->model, "NARX model file from roadprof train (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option(
         "--data", a->data,
         "CSV with t_s (s), optional x_m (m) and acc_fl..acc_roll; road_* columns not needed")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", a->out, "Estimate CSV to write: t_s,x_m,road_fl,..,road_rr")->required();
  app.add_flag("--open-loop", a->open_loop,
               "Diagnostic: feed back the TRUE road_* columns of --data instead of the estimates");
  app.callback([a] { Run(*a); });
}

}  // namespace

ROADPROF_COMMAND(50, "estimate", "Estimate road profiles from accelerations with a NARX model",
                 Setup);
