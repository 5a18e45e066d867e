// GridSort's LibTorch modules from the inside (network.hpp is internal to gridsort; this test links
// LibTorch itself). The decoder's inference path (transposed convolutions as phase convolutions)
// against LibTorch's own ConvTranspose2d.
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
