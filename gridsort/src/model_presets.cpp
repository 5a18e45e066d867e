// Model presets and the arithmetic of their shapes and parameter counts (no LibTorch here, so the
// counts can be checked without building a network).
#include "sortsim/gridsort/model.hpp"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace sortsim::gridsort {

ModelSpec model_preset(const std::string& name, int classes) {
  if (classes < 2) throw std::invalid_argument("a model needs at least 2 classes (background + 1)");
  ModelSpec s;
  s.preset = name;
  s.classes = classes;
  if (name == "paper") {
    // Paper, Sec. 3.1: 132x408 in, encoder of three convolutions to 11x34x64, four ConvLSTM layers,
    // decoder of three layers to 88x408, 1x1 convolution + softmax; 3,362,435 parameters. Four
    // 64-filter ConvLSTM layers with 5x5 kernels hold 3,277,824 of them; the remaining 84,611 are
    // met exactly by 5x5 kernels throughout with encoder channels 16, 16, 64 and decoder channels
    // 16, 32, 16 (the only all-5x5 layout with channels from {8, 16, 24, 32, 48, 64} that does; the
    // paper does not list its channels). Strides 2, 2, 3 take 132x408 to 11x34; the decoder's
    // (2,2), (2,2), (2,3) take 11x34 to 88x408.
    s.input_height_px = 132;
    s.input_width_px = 408;
    s.encoder = {{16, 5, 2, 2}, {16, 5, 2, 2}, {64, 5, 3, 3}};
    s.lstm_layers = 4;
    s.lstm_filters = 64;
    s.lstm_kernel = 5;
    s.decoder = {{16, 5, 2, 2}, {32, 5, 2, 2}, {16, 5, 2, 3}};
    s.output_height_px = 88;
    s.output_width_px = 408;
  } else if (name == "fast") {
    // For a 2-core CPU: half the resolution (0.88 mm/px still puts 5-9 px across a 4-8 mm
    // particle), the same 11x34 feature grid, two 32-filter 5x5 ConvLSTM layers (a particle moves
    // about one feature cell per frame at 1.1 m/s and 200 fps, so a 5x5 kernel sees it move), and a
    // light decoder to 44x204. About 1/7 of the paper's parameters and 1/20 of its operations.
    s.input_height_px = 66;
    s.input_width_px = 204;
    s.encoder = {{16, 5, 2, 2}, {32, 5, 3, 3}, {32, 3, 1, 1}};
    s.lstm_layers = 2;
    s.lstm_filters = 32;
    s.lstm_kernel = 5;
    s.decoder = {{16, 5, 2, 2}, {16, 5, 2, 3}, {8, 3, 1, 1}};
    s.output_height_px = 44;
    s.output_width_px = 204;
  } else {
    throw std::invalid_argument("unknown model preset '" + name + "'; valid: paper, fast");
  }
  return s;
}

std::vector<std::string> model_preset_names() { return {"fast", "paper"}; }

RunMode run_mode(const std::string& name) {
  if (name == "window") return RunMode::window;
  if (name == "streaming") return RunMode::streaming;
  throw std::invalid_argument("unknown mode '" + name + "'; valid: window, streaming");
}

const char* run_mode_name(RunMode m) { return m == RunMode::window ? "window" : "streaming"; }

namespace {

long long conv_params(int in, int out, int k) {
  return static_cast<long long>(in) * out * k * k + out;
}

std::string shape(int c, int h, int w) {
  return std::to_string(c) + "x" + std::to_string(h) + "x" + std::to_string(w);
}

void check_layer(const LayerSpec& l, const char* part, std::size_t i) {
  if (l.out_channels < 1 || l.kernel < 1 || l.stride_rows < 1 || l.stride_cols < 1)
    throw std::invalid_argument(std::string("model spec: ") + part + " layer " +
                                std::to_string(i + 1) +
                                ": channels, kernel and strides must be >= 1");
}

}  // namespace

SpecShapes spec_shapes(const ModelSpec& s) {
  if (s.input_height_px < 1 || s.input_width_px < 1 || s.output_height_px < 1 ||
      s.output_width_px < 1)
    throw std::invalid_argument("model spec: input and output sizes must be >= 1 px");
  if (s.encoder.empty() || s.lstm_layers < 1 || s.lstm_filters < 1 || s.lstm_kernel < 1 ||
      s.lstm_kernel % 2 == 0)
    throw std::invalid_argument(
        "model spec: needs an encoder layer and at least one ConvLSTM layer with an odd kernel");
  SpecShapes out;
  int h = s.input_height_px, w = s.input_width_px;
  for (std::size_t i = 0; i < s.encoder.size(); ++i) {
    const auto& l = s.encoder[i];
    check_layer(l, "encoder", i);
    if (l.kernel % 2 == 0)
      throw std::invalid_argument("model spec: encoder kernels must be odd (same padding)");
    h = (h - 1) / l.stride_rows + 1;  // "same" padding: ceil(h / stride)
    w = (w - 1) / l.stride_cols + 1;
  }
  out.feature_height = h;
  out.feature_width = w;
  out.feature_channels = s.encoder.back().out_channels;
  for (std::size_t i = 0; i < s.decoder.size(); ++i) {
    const auto& l = s.decoder[i];
    check_layer(l, "decoder", i);
    const bool up = l.stride_rows > 1 || l.stride_cols > 1;
    if (!up && l.kernel % 2 == 0)
      throw std::invalid_argument("model spec: decoder kernels at stride 1 must be odd");
    if (up) {
      // ConvTranspose2d with padding (k-1)/2 and output padding s + 2p - k gives exactly s * size;
      // the output padding must lie in [0, s).
      const int p = (l.kernel - 1) / 2;
      for (int st : {l.stride_rows, l.stride_cols}) {
        const int op = st + 2 * p - l.kernel;
        if ((st > 1 && (op < 0 || op >= st)) || (st == 1 && l.kernel % 2 == 0))
          throw std::invalid_argument("model spec: decoder layer " + std::to_string(i + 1) +
                                      ": kernel " + std::to_string(l.kernel) +
                                      " cannot upsample by exactly " + std::to_string(st));
      }
    }
    h *= l.stride_rows;
    w *= l.stride_cols;
  }
  out.decoder_height = h;
  out.decoder_width = w;
  if (h != s.output_height_px || w != s.output_width_px)
    throw std::invalid_argument("model spec: the decoder ends at " + std::to_string(h) + "x" +
                                std::to_string(w) + " but the output is " +
                                std::to_string(s.output_height_px) + "x" +
                                std::to_string(s.output_width_px));
  return out;
}

long long lstm_parameter_count(const ModelSpec& s) {
  long long n = 0;
  int in = s.encoder.empty() ? s.input_channels : s.encoder.back().out_channels;
  for (int l = 0; l < s.lstm_layers; ++l) {
    // One convolution over [x, h] to the four gates (i, f, g, o), with bias: the same count as a
    // Keras ConvLSTM2D (kernel, recurrent kernel, bias).
    n += conv_params(in + s.lstm_filters, 4 * s.lstm_filters, s.lstm_kernel);
    in = s.lstm_filters;
  }
  return n;
}

long long parameter_count(const ModelSpec& s) {
  long long n = 0;
  int in = s.input_channels;
  for (const auto& l : s.encoder) {
    n += conv_params(in, l.out_channels, l.kernel);
    in = l.out_channels;
  }
  n += lstm_parameter_count(s);
  in = s.lstm_filters;
  for (const auto& l : s.decoder) {
    n += conv_params(in, l.out_channels, l.kernel);
    in = l.out_channels;
  }
  n += conv_params(in, s.classes, 1);
  return n;
}

std::string describe(const ModelSpec& s) {
  const SpecShapes sh = spec_shapes(s);
  std::ostringstream o;
  char line[160];
  auto row = [&](const std::string& part, const std::string& op, const std::string& out_shape,
                 long long params) {
    std::snprintf(line, sizeof line, "  %-12s %-32s %-14s %10lld\n", part.c_str(), op.c_str(),
                  out_shape.c_str(), params);
    o << line;
  };
  o << "model '" << s.preset << "': input " << shape(s.input_channels, s.input_height_px,
                                                    s.input_width_px)
    << "\n";
  std::snprintf(line, sizeof line, "  %-12s %-32s %-14s %10s\n", "part", "layer", "output", "params");
  o << line;
  int in = s.input_channels, h = s.input_height_px, w = s.input_width_px;
  for (std::size_t i = 0; i < s.encoder.size(); ++i) {
    const auto& l = s.encoder[i];
    h = (h - 1) / l.stride_rows + 1;
    w = (w - 1) / l.stride_cols + 1;
    row("encoder " + std::to_string(i + 1),
        "conv " + std::to_string(l.kernel) + "x" + std::to_string(l.kernel) + " /" +
            std::to_string(l.stride_rows) + "," + std::to_string(l.stride_cols) + " + ReLU",
        shape(l.out_channels, h, w), conv_params(in, l.out_channels, l.kernel));
    in = l.out_channels;
  }
  for (int l = 0; l < s.lstm_layers; ++l) {
    row("convlstm " + std::to_string(l + 1),
        "ConvLSTM " + std::to_string(s.lstm_kernel) + "x" + std::to_string(s.lstm_kernel),
        shape(s.lstm_filters, sh.feature_height, sh.feature_width),
        conv_params(in + s.lstm_filters, 4 * s.lstm_filters, s.lstm_kernel));
    in = s.lstm_filters;
  }
  for (std::size_t i = 0; i < s.decoder.size(); ++i) {
    const auto& l = s.decoder[i];
    h *= l.stride_rows;
    w *= l.stride_cols;
    const bool up = l.stride_rows > 1 || l.stride_cols > 1;
    row("decoder " + std::to_string(i + 1),
        std::string(up ? "conv-transpose " : "conv ") + std::to_string(l.kernel) + "x" +
            std::to_string(l.kernel) + (up ? " x" + std::to_string(l.stride_rows) + "," +
                                                 std::to_string(l.stride_cols)
                                           : std::string()) +
            " + ReLU",
        shape(l.out_channels, h, w), conv_params(in, l.out_channels, l.kernel));
    in = l.out_channels;
  }
  row("head", "conv 1x1 + softmax", shape(s.classes, h, w), conv_params(in, s.classes, 1));
  o << "  total trainable parameters: " << parameter_count(s) << " (ConvLSTM layers "
    << lstm_parameter_count(s) << ")\n";
  return o.str();
}

ModelGeometry model_geometry(const DatasetInfo& d) {
  ModelGeometry g;
  g.image = d.image;
  g.image_split = d.image_split;
  g.rows = d.rows;
  g.input_frames = d.input_frames;
  g.horizon_frames = d.horizon_frames;
  g.frame_interval = d.frame_interval;
  g.belt_speed = d.belt_speed;
  g.mass_flow = d.mass_flow;
  g.mass_flow_min = g.mass_flow_max = d.mass_flow;
  g.class_names = d.class_names;
  g.class_eject = d.class_eject;
  g.standardisation = d.standardisation;
  return g;
}

}  // namespace sortsim::gridsort
