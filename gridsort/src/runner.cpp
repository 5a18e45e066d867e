// ForecastRunner: a model applied to a camera frame by frame, in window or streaming mode.
#include "network.hpp"

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <deque>
#include <mutex>
#include <stdexcept>

namespace sortsim::gridsort {

namespace {

// The input part of one frame -> standardised [1, 3, H, W] on the model's device, in `dtype`.
torch::Tensor prepare(const Model::Impl& m, const cv::Mat& input_rgb,
                      torch::ScalarType dtype = torch::kFloat32) {
  const auto& g = m.info.geometry;
  if (input_rgb.type() != CV_8UC3 || input_rgb.rows != g.rows.input_rows() ||
      input_rgb.cols != g.image.width_px)
    throw std::invalid_argument(
        "GridSort input part: expected " + std::to_string(g.image.width_px) + "x" +
        std::to_string(g.rows.input_rows()) + " RGB (the trained input part), found " +
        std::to_string(input_rgb.cols) + "x" + std::to_string(input_rgb.rows) + " with " +
        std::to_string(input_rgb.channels()) + " channels");
  cv::Mat r = resize_input(input_rgb, m.info.spec);
  if (!r.isContinuous()) r = r.clone();
  const auto u8 = torch::from_blob(r.data, {1, r.rows, r.cols, 3}, torch::kUInt8);
  const auto x = standardise(u8, g.standardisation, m.device);
  return dtype == torch::kFloat32 ? x : x.to(dtype);
}

// Probabilities [1, C, h, w] (any size) -> CV_32FC(C) HWC.
cv::Mat to_mat(const torch::Tensor& probs) {
  const auto hwc = probs[0].permute({1, 2, 0}).contiguous().to(torch::kCPU);
  const int C = static_cast<int>(hwc.size(2));
  cv::Mat out(static_cast<int>(hwc.size(0)), static_cast<int>(hwc.size(1)), CV_32FC(C));
  std::memcpy(out.data, hwc.data_ptr<float>(), sizeof(float) * hwc.numel());
  return out;
}

// Checkpoints hold float32 whatever the precision (bfloat16 -> float32 -> bfloat16 is exact).
void write_tensor(ArchiveWriter& out, const torch::Tensor& t) {
  const auto c = t.to(torch::kCPU).to(torch::kFloat32).contiguous();
  out.write(std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel()));
}

void read_tensor(ArchiveReader& in, torch::Tensor& t) {
  std::vector<float> v;
  in.read(v);
  if (static_cast<int64_t>(v.size()) != t.numel())
    throw std::runtime_error("GridSort checkpoint: state tensor has the wrong size");
  t = torch::from_blob(v.data(), t.sizes(), torch::kFloat32).clone().to(t.options());
}

}  // namespace

const char* precision_name(Precision p) { return p == Precision::bfloat16 ? "bfloat16" : "float32"; }

Precision precision_from_name(const std::string& name) {
  if (name == "float32") return Precision::float32;
  if (name == "bfloat16") return Precision::bfloat16;
  if (name == "auto") return cpu_has_native_bfloat16() ? Precision::bfloat16 : Precision::float32;
  throw std::invalid_argument("unknown precision '" + name + "'; valid: auto, float32, bfloat16");
}

bool cpu_has_native_bfloat16() {
#if defined(__x86_64__) && defined(__GNUC__)
  return __builtin_cpu_supports("avx512bf16");
#else
  return false;
#endif
}

std::vector<cv::Mat> sequence_probabilities(const Model& model, const std::vector<cv::Mat>& inputs,
                                            int first_output) {
  auto& m = *model.impl();
  torch::NoGradGuard no_grad;
  m.net->eval();
  std::vector<torch::Tensor> frames;
  for (const auto& in : inputs) frames.push_back(prepare(m, in));
  const auto x = torch::cat(frames, 0).unsqueeze(0);  // [1, T, 3, H, W]
  const auto probs = torch::softmax(m.net->forward_sequence(x, first_output), 1);
  std::vector<cv::Mat> out;
  for (int64_t i = 0; i < probs.size(0); ++i) out.push_back(to_mat(probs.slice(0, i, i + 1)));
  return out;
}

struct ForecastRunner::Impl {
  Model model;
  RunMode mode;
  int out_h, out_w, threads;
  Precision precision;
  GridPredictor net{nullptr};  // the model's own network, or its bfloat16 copy
  int N, warmup;
  long long seen = 0;
  // Window: the first ConvLSTM layer's input gates of the last N frames (the part of the window's
  // work that depends on one frame only, computed once per frame: a fast-preset window frame took
  // 15.4 ms instead of 19.3 on one thread, measured 2026-12-22).
  std::deque<torch::Tensor> first_layer_gates;
  std::deque<cv::Mat> inputs;          // window: the last N input parts (for checkpoints)
  LstmState state;                     // streaming
  cv::Mat class_map, probs;
  Impl(Model m, RunMode md, int h, int w, int t, Precision p)
      : model(std::move(m)), mode(md), out_h(h), out_w(w), threads(t), precision(p) {
    const auto& info = model.info();
    N = info.geometry.input_frames;
    warmup = std::max(1, info.warmup_frames);
    auto& mi = *model.impl();
    if (precision == Precision::float32) {
      net = mi.net;
    } else {
      // A copy of the weights, converted: the model (shared with its other users) stays float32.
      {
        // The new module draws initial weights: keep LibTorch's random stream as it was.
        auto gen = at::detail::getDefaultCPUGenerator();
        at::Tensor rng_state;
        {
          std::lock_guard<std::mutex> lock(gen.mutex());
          rng_state = gen.get_state();
        }
        net = GridPredictor(info.spec);  // draws under the generator's own lock
        std::lock_guard<std::mutex> lock(gen.mutex());
        gen.set_state(rng_state);
      }
      weights_from_bytes(net, weights_to_bytes(mi.net), mi.device, "bfloat16 copy");
      net->to(mi.device, dtype());
    }
  }
  torch::ScalarType dtype() const {
    return precision == Precision::bfloat16 ? torch::kBFloat16 : torch::kFloat32;
  }
  void zero() {
    auto& m = *model.impl();
    state = net->zero_state(1, torch::TensorOptions().dtype(dtype()).device(m.device));
  }
  // Paper, Sec. 3.1: the probabilities resized to H_out x W_out, then the most likely class. The
  // resize and the argmax run in OpenCV on the interleaved probabilities: at 49 x 408 px LibTorch's
  // per-op overhead costs more than the arithmetic.
  void output(const torch::Tensor& logits) {
    cv::Mat p = to_mat(torch::softmax(logits.to(torch::kFloat32), 1));
    if (p.rows != out_h || p.cols != out_w)
      cv::resize(p, probs, cv::Size(out_w, out_h), 0, 0, cv::INTER_LINEAR);
    else
      probs = p;
    const int C = probs.channels();
    class_map.create(out_h, out_w, CV_8UC1);
    for (int y = 0; y < out_h; ++y) {
      const float* q = probs.ptr<float>(y);
      uchar* c = class_map.ptr<uchar>(y);
      for (int x = 0; x < out_w; ++x, q += C) {
        int best = 0;
        for (int k = 1; k < C; ++k)
          if (q[k] > q[best]) best = k;
        c[x] = static_cast<uchar>(best);
      }
    }
  }
};

ForecastRunner::ForecastRunner(Model model, RunMode mode, int output_height_px, int output_width_px,
                               int threads, Precision precision)
    : impl_(std::make_unique<Impl>(std::move(model), mode, output_height_px, output_width_px,
                                   threads, precision)) {
  if (output_height_px < 1 || output_width_px < 1)
    throw std::invalid_argument("GridSort output size must be at least 1x1 px");
  impl_->zero();
}

ForecastRunner::~ForecastRunner() = default;
ForecastRunner::ForecastRunner(ForecastRunner&&) noexcept = default;
ForecastRunner& ForecastRunner::operator=(ForecastRunner&&) noexcept = default;

bool ForecastRunner::push(const cv::Mat& input_rgb) {
  auto& r = *impl_;
  auto& m = *r.model.impl();
  auto& net = r.net;
  TorchThreads threads(r.threads);
  torch::NoGradGuard no_grad;
  net->eval();
  const auto feats = net->encode(prepare(m, input_rgb, r.dtype()));
  ++r.seen;
  if (r.mode == RunMode::streaming) {
    const auto h = net->step(feats, r.state);
    if (r.seen < r.warmup) return false;
    r.output(net->decode(h));
    return true;
  }
  r.first_layer_gates.push_back(net->cells.front()->input_gates(feats));
  r.inputs.push_back(input_rgb.clone());
  if (static_cast<int>(r.first_layer_gates.size()) > r.N) {
    r.first_layer_gates.pop_front();
    r.inputs.pop_front();
  }
  if (static_cast<int>(r.first_layer_gates.size()) < r.N) return false;
  // The paper's way: the window from zero state; only per-frame work is reused.
  const std::vector<torch::Tensor> window(r.first_layer_gates.begin(), r.first_layer_gates.end());
  r.output(net->decode(net->window_from_input_gates(window)));
  return true;
}

const cv::Mat& ForecastRunner::class_map() const { return impl_->class_map; }
const cv::Mat& ForecastRunner::probabilities() const { return impl_->probs; }
long long ForecastRunner::frames_seen() const { return impl_->seen; }
RunMode ForecastRunner::mode() const { return impl_->mode; }
Precision ForecastRunner::precision() const { return impl_->precision; }
const Model& ForecastRunner::model() const { return impl_->model; }

void ForecastRunner::reset() {
  impl_->seen = 0;
  impl_->first_layer_gates.clear();
  impl_->inputs.clear();
  impl_->zero();
}

void ForecastRunner::save_state(ArchiveWriter& out) const {
  const auto& r = *impl_;
  out.tag("gridsort_runner");
  out.write<int>(static_cast<int>(r.mode));
  out.write<long long>(r.seen);
  if (r.mode == RunMode::window) {
    out.write<std::uint64_t>(r.inputs.size());
    for (const auto& in : r.inputs) {
      const cv::Mat c = in.isContinuous() ? in : in.clone();
      out.write(std::vector<unsigned char>(c.data, c.data + c.total() * c.elemSize()));
    }
  } else {
    for (std::size_t l = 0; l < r.state.h.size(); ++l) {
      write_tensor(out, r.state.h[l]);
      write_tensor(out, r.state.c[l]);
    }
  }
}

void ForecastRunner::load_state(ArchiveReader& in) {
  auto& r = *impl_;
  in.tag("gridsort_runner");
  if (in.read<int>() != static_cast<int>(r.mode))
    throw std::runtime_error("GridSort checkpoint was written in the other mode (window/streaming)");
  const long long seen = in.read<long long>();
  reset();
  if (r.mode == RunMode::window) {
    const auto n = in.read<std::uint64_t>();
    const auto& g = r.model.info().geometry;
    std::vector<cv::Mat> frames;
    for (std::uint64_t i = 0; i < n; ++i) {
      std::vector<unsigned char> bytes;
      in.read(bytes);
      cv::Mat f(g.rows.input_rows(), g.image.width_px, CV_8UC3);
      if (bytes.size() != f.total() * f.elemSize())
        throw std::runtime_error("GridSort checkpoint: stored frame has the wrong size");
      std::memcpy(f.data, bytes.data(), bytes.size());
      frames.push_back(f);
    }
    // Re-encoding the kept frames gives the same gates bit for bit (same code, same threads).
    auto& m = *r.model.impl();
    TorchThreads threads(r.threads);
    torch::NoGradGuard no_grad;
    r.net->eval();
    for (const auto& f : frames) {
      r.first_layer_gates.push_back(r.net->cells.front()->input_gates(r.net->encode(prepare(m, f, r.dtype()))));
      r.inputs.push_back(f);
    }
  } else {
    for (std::size_t l = 0; l < r.state.h.size(); ++l) {
      read_tensor(in, r.state.h[l]);
      read_tensor(in, r.state.c[l]);
    }
  }
  r.seen = seen;
}

}  // namespace sortsim::gridsort
