// The LibTorch modules behind gridsort::Model (internal: only gridsort's own .cpp files include it).
// Style of the LibTorch C++ examples: `struct FooImpl : torch::nn::Module`, register_module,
// TORCH_MODULE.
#pragma once

#include "sortsim/gridsort/model.hpp"

#include <torch/torch.h>

#include <utility>
#include <vector>

namespace sortsim::gridsort {

// ConvLSTM (Shi et al. 2015, without peepholes, as Keras' ConvLSTM2D): one convolution over [x, h]
// gives the input, forget, cell and output gates.
struct ConvLSTMCellImpl : torch::nn::Module {
  ConvLSTMCellImpl(int in_channels, int filters, int kernel);
  // (h, c) -> (h', c')
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& x, const torch::Tensor& h,
                                                  const torch::Tensor& c);
  // The same gates split by what they read (inference): conv(x, W_x) + b, which depends on the
  // input only, plus conv(h, W_h). A window of the paper's mode re-runs every frame N times from
  // zero state; the first layer's input part can be computed once per frame and kept, and at the
  // window's first step h = c = 0 leaves only the input part. Equal to forward() to float rounding.
  torch::Tensor input_gates(const torch::Tensor& x);
  std::pair<torch::Tensor, torch::Tensor> forward_from_input_gates(const torch::Tensor& x_gates,
                                                                   const torch::Tensor& h,
                                                                   const torch::Tensor& c,
                                                                   bool zero_state);
  torch::nn::Conv2d gates{nullptr};
  int filters = 0;

 private:
  struct SplitWeights {
    torch::Tensor input, hidden;  // [4F, C_in, k, k], [4F, F, k, k], contiguous
    const void* source = nullptr;  // gates' weight storage and version they were cut from
    int64_t version = -1;
  } split_;
  const SplitWeights& split();
};
TORCH_MODULE(ConvLSTMCell);

struct LstmState {
  std::vector<torch::Tensor> h, c;  // per layer, [B, F, h, w]
};

struct GridPredictorImpl : torch::nn::Module {
  explicit GridPredictorImpl(const ModelSpec& spec);
  // Standardised frames [B, 3, H, W] -> features [B, C, h, w]. Per frame, so a window's frames can
  // be encoded once and kept.
  torch::Tensor encode(const torch::Tensor& frames);
  LstmState zero_state(int64_t batch, const torch::TensorOptions& options) const;
  // One ConvLSTM step through all layers; returns the top layer's h.
  torch::Tensor step(const torch::Tensor& features, LstmState& state);
  // Window mode at inference: the first layer's input gates of each frame (cells[0]->input_gates
  // of its features), oldest first; runs them from zero state and returns the top layer's h.
  torch::Tensor window_from_input_gates(const std::vector<torch::Tensor>& first_layer_gates);
  // Top h [B, F, h, w] -> logits [B, classes, H_pred, W_pred].
  torch::Tensor decode(const torch::Tensor& top_h);
  // Frames [B, T, 3, H, W] from zero state; logits of the steps t >= first_output, stacked as
  // [B * (T - first_output), classes, H_pred, W_pred] (b major). Window mode: first_output = T - 1.
  torch::Tensor forward_sequence(const torch::Tensor& frames, int first_output);
  void initialise();  // weights as described in network.cpp

  ModelSpec spec;
  SpecShapes shapes;
  // Layers held by type and called directly: through nn::Sequential's type-erased calls the
  // encoder took 2.4 ms of CPU per frame instead of 0.4 ms (LibTorch 1.13, measured).
  std::vector<torch::nn::Conv2d> encoder;
  // The transposed convolution rewritten for inference as one ordinary convolution with a kernel
  // per output phase (sub-pixel convolution, Shi et al. 2016) and a pixel shuffle: LibTorch 1.13
  // runs a transposed convolution as GEMM + col2im, 2.3 of 7.8 ms of a fast-preset frame on one
  // thread and no faster on two; as an ordinary convolution it goes to oneDNN. Built from `up`'s
  // weights when they change.
  struct PhaseConvolution {
    torch::Tensor weight, bias;  // [Cout * s_r * s_c, Cin, J_r, J_c], [Cout * s_r * s_c]
    int64_t stride[2] = {1, 1};
    int64_t pad[4] = {0, 0, 0, 0};  // constant_pad_nd order: cols before, after, rows before, after
    const void* source = nullptr;   // `up`'s weight storage and version it was built from
    int64_t version = -1;
  };
  struct DecoderLayer {
    torch::nn::ConvTranspose2d up{nullptr};  // stride > 1
    torch::nn::Conv2d same{nullptr};         // stride 1
    PhaseConvolution phases;
  };
  // up(x) through `phases` (same result to float rounding). Used when not training, with no grad,
  // on the CPU; training and the GPU keep the module.
  static torch::Tensor transposed_by_phases(DecoderLayer& d, const torch::Tensor& x);
  std::vector<DecoderLayer> decoder;
  std::vector<ConvLSTMCell> cells;
  torch::nn::Conv2d head{nullptr};
};
TORCH_MODULE(GridPredictor);

struct Model::Impl {
  ModelInfo info;
  GridPredictor net{nullptr};
  std::string device_name = "cpu";
  torch::Device device{torch::kCPU};
};

// The input part as the network wants it: resized to the model's input (area averaging), 8-bit RGB.
cv::Mat resize_input(const cv::Mat& rgb, const ModelSpec& spec);
// A target class map resized to the network's output (nearest: classes are not averaged).
cv::Mat resize_target(const cv::Mat& classes, const ModelSpec& spec);
// 8-bit frames [B, H, W, 3] -> standardised float [B, 3, H, W] (paper, Sec. 3.1). The one place the
// standardisation is applied, in training and in use alike.
torch::Tensor standardise(const torch::Tensor& u8_bhwc, const Standardisation& s,
                          const torch::Device& device);

// Sets the OpenMP threads LibTorch uses for the scope and restores the caller's afterwards (LibTorch
// sets the process's OpenMP default, which the DEM shares).
class TorchThreads {
 public:
  explicit TorchThreads(int threads);
  ~TorchThreads();
  TorchThreads(const TorchThreads&) = delete;
  TorchThreads& operator=(const TorchThreads&) = delete;

 private:
  int previous_ = 0;
  bool active_ = false;
};

// Parameters and buffers to/from bytes (the model file's and the checkpoint's weights).
std::string weights_to_bytes(GridPredictor& net);
void weights_from_bytes(GridPredictor& net, const std::string& bytes, const torch::Device& device,
                        const std::string& what);

}  // namespace sortsim::gridsort
