#pragma once
// Random NARX networks and data for the nn tests.
#include <cstdlib>
#include <string>
#include <vector>

#include "roadprof/common/rng.h"
#include "roadprof/nn/narx.h"

namespace roadprof::nn::testutil {

// Seed offset of the tests that threshold a trained number, from the
// environment variable ROADPROF_TEST_SEED_OFFSET (default 0). The spreads
// written beside those thresholds were measured with offsets 0..9:
//   for k in $(seq 0 9); do ROADPROF_TEST_SEED_OFFSET=$k build/bin/nn_test
//     --gtest_filter='TrainNarx*'; done
inline std::uint64_t SeedOffset() {
  const char* s = std::getenv("ROADPROF_TEST_SEED_OFFSET");
  return s ? std::strtoull(s, nullptr, 10) : 0;
}

// A random model with nu inputs, ny outputs and the given delays / hidden
// layers; scaling maps [-2, 3] (inputs) and [-0.1, 0.2] (outputs) to [-1, 1].
inline NarxModel RandomModel(int nu, int ny, std::vector<int> din, std::vector<int> dfb,
                             std::vector<int> hidden, std::uint64_t seed,
                             Activation act = Activation::kTanh, double weight_gain = 1.0) {
  NarxModel m;
  for (int i = 0; i < nu; ++i) m.input_channels.push_back("u" + std::to_string(i));
  for (int i = 0; i < ny; ++i) m.output_channels.push_back("y" + std::to_string(i));
  m.sample_rate_hz = 100.0;
  m.input_delays = din;
  m.feedback_delays = dfb;
  m.shape = NarxShape(nu, ny, din, dfb, hidden, act);
  m.input_scaling = {Vec::Constant(nu, -2.0), Vec::Constant(nu, 3.0)};
  m.output_scaling = {Vec::Constant(ny, -0.1), Vec::Constant(ny, 0.2)};
  Rng rng(seed);
  InitNguyenWidrow(m.shape, rng, &m.weights);
  m.weights *= weight_gain;
  return m;
}

// Smooth-ish random input: white noise through a first-order low pass.
inline Mat RandomInput(long n, int nu, std::uint64_t seed, double lo = -2.0, double hi = 3.0) {
  Rng rng(seed);
  Mat u(n, nu);
  Vec s = Vec::Zero(nu);
  for (long t = 0; t < n; ++t)
    for (int c = 0; c < nu; ++c) {
      s(c) = 0.7 * s(c) + 0.3 * rng.Uniform(-1.0, 1.0) * 3.0;
      u(t, c) = lo + (hi - lo) * 0.5 * (std::tanh(s(c)) + 1.0);
    }
  return u;
}

}  // namespace roadprof::nn::testutil
