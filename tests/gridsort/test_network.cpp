// GridSort's LibTorch modules from the inside (network.hpp is internal to gridsort; this test links
// LibTorch itself). The inference paths against the modules as trained: the decoder's transposed
// convolutions as phase convolutions against LibTorch's ConvTranspose2d, and the ConvLSTM gates
// split into input and hidden parts (window mode) against the one convolution over [x, h].
#include "../../gridsort/src/network.hpp"

#include <gtest/gtest.h>

using namespace sortsim::gridsort;

namespace {

// Largest |a - b| relative to the largest |b|.
double relative_difference(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).abs().max().item<double>() / b.abs().max().item<double>();
}

torch::Tensor decode_both_ways(GridPredictor& net, const torch::Tensor& h, torch::Tensor* reference) {
  net->train();
  {
    torch::NoGradGuard no_grad;  // training mode: the modules' ConvTranspose2d
    *reference = net->decode(h);
  }
  net->eval();
  torch::NoGradGuard no_grad;  // inference: the phase convolutions
  return net->decode(h);
}

void check_preset(const std::string& preset) {
  torch::manual_seed(3);
  ModelSpec spec = model_preset(preset, 3);
  GridPredictor net(spec);
  // Biases too, which the default initialisation leaves at zero in places.
  for (auto& p : net->parameters()) torch::nn::init::uniform_(p, -0.2, 0.2);
  const auto& s = net->shapes;
  const auto h = torch::randn({2, spec.lstm_filters, s.feature_height, s.feature_width});
  torch::Tensor reference;
  const auto fast = decode_both_ways(net, h, &reference);
  ASSERT_EQ(fast.sizes(), reference.sizes()) << preset;
  // Float sums in another order: rounding only.
  EXPECT_LT(relative_difference(fast, reference), 1e-5) << preset;

  // New weights (an optimiser step) rebuild the phase kernels.
  {
    torch::NoGradGuard no_grad;
    for (auto& d : net->decoder)
      if (d.up) d.up->weight.mul_(-0.5);
  }
  const auto after = decode_both_ways(net, h, &reference);
  EXPECT_LT(relative_difference(after, reference), 1e-5) << preset << " after a weight change";
  EXPECT_GT(relative_difference(after, fast), 1e-2) << preset << ": stale phase kernels";
}

}  // namespace

TEST(GridsortNetwork, DecoderPhaseConvolutionsEqualTransposedConvolutionFastPreset) {
  check_preset("fast");
}

TEST(GridsortNetwork, DecoderPhaseConvolutionsEqualTransposedConvolutionPaperPreset) {
  check_preset("paper");
}

namespace {

void check_split_gates(const std::string& preset) {
  torch::manual_seed(5);
  ModelSpec spec = model_preset(preset, 3);
  GridPredictor net(spec);
  for (auto& p : net->parameters()) torch::nn::init::uniform_(p, -0.2, 0.2);
  net->eval();
  torch::NoGradGuard no_grad;
  const auto& s = net->shapes;
  const int N = 4;
  std::vector<torch::Tensor> features, gates;
  for (int t = 0; t < N; ++t) {
    features.push_back(torch::randn({2, spec.encoder.back().out_channels, s.feature_height, s.feature_width}));
    gates.push_back(net->cells.front()->input_gates(features.back()));
  }
  auto window = [&] {
    LstmState state = net->zero_state(2, features.front().options());
    torch::Tensor h;
    for (const auto& f : features) h = net->step(f, state);
    return h;
  };
  const auto reference = window();
  EXPECT_LT(relative_difference(net->window_from_input_gates(gates), reference), 1e-5) << preset;

  // One cell from a non-zero state, and the zero-state shortcut against a real zero state.
  auto& cell = net->cells.back();
  const auto x = torch::randn({2, spec.lstm_filters, s.feature_height, s.feature_width});
  const auto h = torch::randn_like(x), c = torch::randn_like(x), zero = torch::zeros_like(x);
  const auto [h1, c1] = cell->forward(x, h, c);
  const auto [h2, c2] = cell->forward_from_input_gates(cell->input_gates(x), h, c, false);
  EXPECT_LT(relative_difference(h2, h1), 1e-5) << preset;
  EXPECT_LT(relative_difference(c2, c1), 1e-5) << preset;
  const auto [h3, c3] = cell->forward(x, zero, zero);
  const auto [h4, c4] = cell->forward_from_input_gates(cell->input_gates(x), zero, zero, true);
  EXPECT_LT(relative_difference(h4, h3), 1e-5) << preset << " zero state";
  EXPECT_LT(relative_difference(c4, c3), 1e-5) << preset << " zero state";

  // New weights (an optimiser step) cut new split weights.
  for (auto& cl : net->cells) cl->gates->weight.mul_(-0.5);
  std::vector<torch::Tensor> gates_after;
  for (const auto& f : features) gates_after.push_back(net->cells.front()->input_gates(f));
  const auto after = window();
  EXPECT_LT(relative_difference(net->window_from_input_gates(gates_after), after), 1e-5)
      << preset << " after a weight change";
  EXPECT_GT(relative_difference(after, reference), 1e-2) << preset << ": the weights did not change";
}

}  // namespace

TEST(GridsortNetwork, SplitConvLstmGatesEqualTheConvolutionOverInputAndStateFastPreset) {
  check_split_gates("fast");
}

TEST(GridsortNetwork, SplitConvLstmGatesEqualTheConvolutionOverInputAndStatePaperPreset) {
  check_split_gates("paper");
}
