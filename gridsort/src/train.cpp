// Training loop, checkpoints and resume.
#include "sortsim/gridsort/training.hpp"

#include "info_json.hpp"
#include "network.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/core/rng.hpp"
#include "sortsim/gridsort/evaluation.hpp"

#include <omp.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace sortsim::gridsort {

namespace fs = std::filesystem;

namespace {

constexpr char kCheckpointMagic[] = "SORTSIM-GRIDSORT-CHECKPOINT\n";

// Frames decoded once, resized to the network's sizes, in one block each (inputs [S, H, W, 3],
// targets [S, Ho, Wo]); slot[position] says where a stored frame is (-1: not cached).
struct FrameCache {
  torch::Tensor inputs, targets;
  std::vector<int> slot;
};

FrameCache cache_split(const Dataset& data, const ModelSpec& spec, Split split) {
  FrameCache c;
  const int F = data.frame_count();
  c.slot.assign(F, -1);
  std::vector<int> positions;
  for (int p = 0; p < F; ++p)
    if (data.split_of(p) == split) {
      c.slot[p] = static_cast<int>(positions.size());
      positions.push_back(p);
    }
  const int64_t S = static_cast<int64_t>(positions.size());
  c.inputs = torch::empty({S, spec.input_height_px, spec.input_width_px, 3}, torch::kUInt8);
  c.targets = torch::empty({S, spec.output_height_px, spec.output_width_px}, torch::kUInt8);
  const std::size_t in_bytes = static_cast<std::size_t>(spec.input_height_px) * spec.input_width_px * 3;
  const std::size_t t_bytes = static_cast<std::size_t>(spec.output_height_px) * spec.output_width_px;
  info("train: caching " + std::to_string(S) + " " + split_name(split) + " frames (" +
       std::to_string((S * (in_bytes + t_bytes)) >> 20) + " MiB)");
  Progress progress("decode", static_cast<double>(S));
  std::string error;
  long long done = 0;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < S; ++i) {
    try {
      const cv::Mat in = resize_input(data.input_rgb(positions[i]), spec);
      const cv::Mat t = resize_target(data.target_classes(positions[i]), spec);
      const cv::Mat inc = in.isContinuous() ? in : in.clone();
      const cv::Mat tc = t.isContinuous() ? t : t.clone();
      std::memcpy(c.inputs[i].data_ptr<uint8_t>(), inc.data, in_bytes);
      std::memcpy(c.targets[i].data_ptr<uint8_t>(), tc.data, t_bytes);
    } catch (const std::exception& e) {
#pragma omp critical
      error = e.what();
    }
#pragma omp atomic
    ++done;
    if (omp_get_thread_num() == 0) progress.update(static_cast<double>(done));
  }
  if (!error.empty()) throw std::runtime_error(error);
  progress.finish();
  return c;
}

// The paper's loss: per target image, each pixel weighs C / (pixels of its class in that image), so
// every class present counts the same however small it is; summed over pixels, averaged over images.
torch::Tensor weighted_cross_entropy(const torch::Tensor& logits, const torch::Tensor& target) {
  const int64_t M = logits.size(0), C = logits.size(1);
  const auto flat = target.view({M, -1});
  const auto counts = torch::zeros({M, C}, logits.options())
                          .scatter_add_(1, flat, torch::ones(flat.sizes(), logits.options()));
  const auto weight = (static_cast<double>(C) / counts.clamp_min(1.0)).gather(1, flat).view_as(target);
  const auto ce = torch::nn::functional::cross_entropy(
      logits, target, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kNone));
  return (weight * ce).sum() / static_cast<double>(M);
}

void set_learning_rate(torch::optim::Adam& opt, double lr) {
  for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
}

json options_json(const TrainOptions& o, const Dataset& data, int data_frames,
                  const ModelSpec& spec) {
  return {{"data_dir", o.data_dir},
          {"more_data_dirs", o.more_data_dirs},
          {"spec", to_json(spec)},
          {"data_frames", data_frames},
          {"data_source", data.info().source + ":" + data.info().source_path},
          {"data_targets", data.info().targets},
          {"preset", o.preset},
          {"mode", run_mode_name(o.mode)},
          {"batch_size", o.batch_size},
          {"learning_rate", o.learning_rate},
          {"lr_decay", o.lr_decay},
          {"warmup_frames", o.warmup_frames},
          {"outputs_per_sequence", o.outputs_per_sequence},
          {"sequence_stride", o.sequence_stride},
          {"initialised_from", o.init_path},
          {"standardisation", o.standardisation},
          {"seed", o.seed},
          {"max_batches_per_epoch", o.max_batches_per_epoch},
          {"threads", o.threads}};
}

json epoch_json(const EpochReport& e) {
  return {{"epoch", e.epoch},
          {"mean_loss", e.mean_loss},
          {"learning_rate", e.learning_rate},
          {"batches", e.batches},
          {"seconds", e.seconds},
          {"validation_pixel_accuracy", e.validation_pixel_accuracy},
          {"validation_mean_class_accuracy", e.validation_mean_class_accuracy},
          {"validation_class_accuracy", e.validation_class_accuracy}};
}

EpochReport epoch_from_json(const json& j) {
  EpochReport e;
  e.epoch = j.at("epoch").get<int>();
  e.mean_loss = j.at("mean_loss").get<double>();
  e.learning_rate = j.at("learning_rate").get<double>();
  e.batches = j.at("batches").get<long long>();
  e.seconds = j.at("seconds").get<double>();
  e.seconds_per_batch = e.batches ? e.seconds / e.batches : 0.0;
  e.validation_pixel_accuracy = j.at("validation_pixel_accuracy").get<double>();
  e.validation_mean_class_accuracy = j.at("validation_mean_class_accuracy").get<double>();
  e.validation_class_accuracy = j.at("validation_class_accuracy").get<std::vector<double>>();
  return e;
}

std::string blob(const std::string& s) {
  std::string out(8, '\0');
  const std::uint64_t n = s.size();
  std::memcpy(out.data(), &n, 8);
  return out + s;
}

std::string take_blob(const std::string& bytes, std::size_t& pos, const std::string& what) {
  std::uint64_t n = 0;
  if (pos + 8 > bytes.size()) throw std::runtime_error(what + ": truncated checkpoint");
  std::memcpy(&n, bytes.data() + pos, 8);
  pos += 8;
  if (pos + n > bytes.size()) throw std::runtime_error(what + ": truncated checkpoint");
  std::string s = bytes.substr(pos, n);
  pos += n;
  return s;
}

// A data set trained on beside the first must feed the same network the same way.
void check_compatible(const DatasetInfo& a, const std::string& a_dir, const DatasetInfo& b,
                      const std::string& b_dir) {
  auto differ = [&](const std::string& what, const std::string& va, const std::string& vb) {
    throw std::invalid_argument("--data: '" + b_dir + "' cannot be trained on with '" + a_dir +
                                "': its " + what + " is " + vb + ", expected " + va + " as there");
  };
  auto num = [](double x) { return config::format_double(x); };
  if (a.image.width_px != b.image.width_px || a.image.height_px != b.image.height_px)
    differ("camera image", std::to_string(a.image.width_px) + " x " + std::to_string(a.image.height_px) + " px",
           std::to_string(b.image.width_px) + " x " + std::to_string(b.image.height_px) + " px");
  if (a.input_frames != b.input_frames)
    differ("input_frames", std::to_string(a.input_frames), std::to_string(b.input_frames));
  if (a.horizon_frames != b.horizon_frames)
    differ("horizon_frames", std::to_string(a.horizon_frames), std::to_string(b.horizon_frames));
  if (a.class_names != b.class_names) {
    auto join = [](const std::vector<std::string>& v) {
      std::string r;
      for (const auto& x : v) r += (r.empty() ? "" : ", ") + x;
      return r;
    };
    differ("classes", join(a.class_names), join(b.class_names));
  }
  if (std::fabs(a.frame_interval - b.frame_interval) > 1e-12 * a.frame_interval)
    differ("frame interval", num(a.frame_interval) + " s", num(b.frame_interval) + " s");
  if (std::fabs(a.belt_speed - b.belt_speed) > 1e-9)
    differ("belt speed", num(a.belt_speed) + " m/s", num(b.belt_speed) + " m/s");
}

}  // namespace

TrainReport train(const TrainOptions& o_in) {
  TrainOptions o = o_in;
  if (o.data_dir.empty()) throw std::invalid_argument("--data: the data set folder is required");
  if (o.out_path.empty()) throw std::invalid_argument("--out: the model file is required");
  if (o.epochs < 1) throw std::invalid_argument("--epochs must be at least 1");
  if (o.batch_size < 1) throw std::invalid_argument("--batch must be at least 1");
  if (!(o.learning_rate > 0)) throw std::invalid_argument("--lr must be > 0");
  if (!(o.lr_decay > 0 && o.lr_decay <= 1)) throw std::invalid_argument("--lr-decay must be in (0, 1]");
  check_device(o.device);
  std::vector<Dataset> sets;
  std::vector<std::string> dirs{o.data_dir};
  dirs.insert(dirs.end(), o.more_data_dirs.begin(), o.more_data_dirs.end());
  for (const auto& d : dirs) {
    sets.push_back(Dataset::open(d));
    if (sets.size() > 1) check_compatible(sets.front().info(), o.data_dir, sets.back().info(), d);
  }
  const Dataset& data = sets.front();
  const DatasetInfo& di = data.info();
  int data_frames = 0;
  for (const auto& d : sets) data_frames += d.frame_count();
  TrainReport report;
  report.model_path = o.out_path;
  report.checkpoint_path = o.out_path + ".checkpoint";

  // Resume: the checkpoint's settings win (the run must continue as it began), but not --epochs.
  json checkpoint_header;
  std::string checkpoint_weights, checkpoint_optimizer;
  if (o.resume) {
    if (!fs::exists(report.checkpoint_path))
      throw std::invalid_argument("--resume: no checkpoint '" + report.checkpoint_path + "'");
    const std::string bytes = io::read_file(report.checkpoint_path);
    const std::size_t magic = sizeof(kCheckpointMagic) - 1;
    if (bytes.compare(0, magic, kCheckpointMagic) != 0)
      throw std::runtime_error("'" + report.checkpoint_path + "' is not a GridSort checkpoint");
    std::size_t pos = magic;
    checkpoint_header = json::parse(take_blob(bytes, pos, report.checkpoint_path));
    checkpoint_weights = take_blob(bytes, pos, report.checkpoint_path);
    checkpoint_optimizer = take_blob(bytes, pos, report.checkpoint_path);
    const json& so = checkpoint_header.at("options");
    if (so.at("data_frames").get<int>() != data_frames)
      throw std::invalid_argument("--resume: the checkpoint was trained on data of " +
                                  std::to_string(so.at("data_frames").get<int>()) +
                                  " frames, '" + o.data_dir + "'" +
                                  (sets.size() > 1 ? " and the other --data" : "") + " hold " +
                                  std::to_string(data_frames));
    o.preset = so.at("preset").get<std::string>();
    o.spec = model_spec_from_json(so.at("spec"), report.checkpoint_path);
    o.mode = run_mode(so.at("mode").get<std::string>());
    o.batch_size = so.at("batch_size").get<int>();
    o.learning_rate = so.at("learning_rate").get<double>();
    o.lr_decay = so.at("lr_decay").get<double>();
    o.warmup_frames = so.at("warmup_frames").get<int>();
    o.outputs_per_sequence = so.at("outputs_per_sequence").get<int>();
    o.sequence_stride = so.value("sequence_stride", 0);  // absent in checkpoints before 2026-12-24
    o.init_path = so.value("initialised_from", std::string());
    o.standardisation = so.value("standardisation", std::string("data"));  // before 2026-12-25
    o.seed = so.at("seed").get<std::uint64_t>();
    o.max_batches_per_epoch = so.at("max_batches_per_epoch").get<long long>();
    for (const auto& e : checkpoint_header.at("history")) report.epochs.push_back(epoch_from_json(e));
  }

  const int N = di.input_frames, P = di.horizon_frames;
  const int W = o.mode == RunMode::window ? N : (o.warmup_frames > 0 ? o.warmup_frames : N);
  const int T_out = o.mode == RunMode::window ? 1 : o.outputs_per_sequence;
  if (T_out < 1) throw std::invalid_argument("--outputs must be at least 1");
  if (o.sequence_stride < 0) throw std::invalid_argument("--stride must be >= 0");
  if (o.standardisation != "data" && o.standardisation != "init")
    throw std::invalid_argument("--standardisation must be 'data' or 'init', not '" + o.standardisation + "'");
  const int stride = o.sequence_stride > 0 ? o.sequence_stride : T_out;
  const int L = W + T_out - 1;  // input frames per training item
  ModelInfo mi;
  if (o.preset.empty()) {
    mi.spec = o.spec;
    mi.spec.classes = di.classes();
    spec_shapes(mi.spec);
  } else {
    mi.spec = model_preset(o.preset, di.classes());
  }
  mi.geometry = model_geometry(di);
  for (const auto& d : sets) {
    if (!(d.info().mass_flow > 0.0 && mi.geometry.mass_flow > 0.0)) continue;  // 0: unknown
    mi.geometry.mass_flow_min = std::min(mi.geometry.mass_flow_min, d.info().mass_flow);
    mi.geometry.mass_flow_max = std::max(mi.geometry.mass_flow_max, d.info().mass_flow);
  }
  mi.trained_for = o.mode;
  mi.warmup_frames = W;
  std::optional<Model> init;
  if (!o.init_path.empty()) {
    init = Model::load(o.init_path, o.device);
    // The weights carry what the --init model learnt: its feeds stay in the range it serves.
    const ModelGeometry& before = init->info().geometry;
    auto& g = mi.geometry;
    if (before.mass_flow_min > 0.0 && g.mass_flow > 0.0) {
      g.mass_flow_min = std::min(g.mass_flow_min, before.mass_flow_min);
      g.mass_flow_max = std::max(g.mass_flow_max, before.mass_flow_max);
    }
    // The first layer learnt the init's standardisation; another one shifts every input.
    const Standardisation &was = before.standardisation, &now = g.standardisation;
    double shift = 0.0;  // largest change of a channel's mean, in the init's standard deviations
    for (int c = 0; c < 3; ++c)
      shift = std::max(shift, std::fabs(now.mean[c] - was.mean[c]) / std::sqrt(was.variance[c]));
    if (o.standardisation == "init") {
      g.standardisation = was;
    } else if (shift > 0.1) {
      char msg[320];
      std::snprintf(msg, sizeof msg,
                    "train: '%s' standardises its inputs with channel means %.1f %.1f %.1f, the "
                    "--init model with %.1f %.1f %.1f (a shift of %.2f of its standard deviation): "
                    "training re-learns the first layer; --standardisation init keeps the model's",
                    o.data_dir.c_str(), now.mean[0], now.mean[1], now.mean[2], was.mean[0],
                    was.mean[1], was.mean[2], shift);
      warn(msg);
    }
  } else if (o.standardisation == "init") {
    throw std::invalid_argument("--standardisation init needs --init MODEL");
  }
  // A training item: (data set, first input frame), the sets one after the other.
  std::vector<std::pair<int, int>> items;
  for (std::size_t d = 0; d < sets.size(); ++d) {
    std::vector<int> v;
    if (o.mode == RunMode::window) {
      v = sets[d].window_samples(Split::train);
      for (int& j : v) j -= N - 1;  // first input frame
    } else {
      v = sets[d].sequence_starts(Split::train, L, stride);
    }
    if (v.empty())
      throw std::runtime_error("data set '" + dirs[d] + "' has no training " +
                               (o.mode == RunMode::window ? "windows" : "sequences") + " of " +
                               std::to_string(L) + " frames + horizon " + std::to_string(P) +
                               " (too few frames)");
    for (int j : v) items.emplace_back(static_cast<int>(d), j);
  }
  report.training_items = static_cast<long long>(items.size());

  TorchThreads threads(o.threads);
  Model model = Model::create(mi, o.seed, o.device);
  auto& m = *model.impl();
  if (!checkpoint_weights.empty()) {
    weights_from_bytes(m.net, checkpoint_weights, m.device, report.checkpoint_path);
  } else if (init) {
    if (to_json(init->info().spec) != to_json(mi.spec))
      throw std::invalid_argument("--init: '" + o.init_path + "' is a different network (" +
                                  describe(init->info().spec) + ") from the one to train (" +
                                  describe(mi.spec) + ")");
    weights_from_bytes(m.net, weights_to_bytes(init->impl()->net), m.device, o.init_path);
    info("train: initial weights from '" + o.init_path + "'");
  }
  report.parameters = model.parameter_count();
  info(describe(mi.spec) + "  paper's model: 3362435 parameters; this one: " +
       std::to_string(report.parameters));
  torch::optim::Adam optimizer(m.net->parameters(), torch::optim::AdamOptions(o.learning_rate));
  if (!checkpoint_optimizer.empty()) {
    torch::serialize::InputArchive a;
    std::istringstream in(checkpoint_optimizer);
    a.load_from(in);
    optimizer.load(a);
  }

  if (data.window_samples(Split::validation).empty())
    warn("train: the validation split holds no window of N + P = " + std::to_string(N + P) +
         " consecutive frames (validation accuracy is not available); use a longer data set or "
         "fewer --split-blocks in sortsim dataset");
  // One cache per set; a batch's frames are gathered from them in the batch's order.
  std::vector<FrameCache> caches;
  for (const auto& d : sets) caches.push_back(cache_split(d, mi.spec, Split::train));
  const int start_epoch = static_cast<int>(report.epochs.size());
  const long long per_epoch_all = (report.training_items + o.batch_size - 1) / o.batch_size;
  const long long per_epoch =
      o.max_batches_per_epoch > 0 ? std::min(per_epoch_all, o.max_batches_per_epoch) : per_epoch_all;
  Progress progress("train", static_cast<double>(per_epoch * (o.epochs - start_epoch)));
  long long batches_done = 0;
  std::string last_val;
  for (int epoch = start_epoch; epoch < o.epochs; ++epoch) {
    EpochReport er;
    er.epoch = epoch + 1;
    er.learning_rate = o.learning_rate * std::pow(o.lr_decay, epoch);
    set_learning_rate(optimizer, er.learning_rate);
    // A fixed order per (seed, epoch): a resumed run sees the same batches as an unbroken one.
    std::vector<std::pair<int, int>> order = items;
    Rng rng(o.seed, 1000 + static_cast<std::uint64_t>(epoch));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    const auto t0 = std::chrono::steady_clock::now();
    m.net->train();
    double loss_sum = 0.0;
    for (long long b = 0; b < per_epoch; ++b) {
      const std::size_t lo = static_cast<std::size_t>(b) * o.batch_size;
      const std::size_t hi = std::min(order.size(), lo + o.batch_size);
      const int64_t B = static_cast<int64_t>(hi - lo);
      torch::Tensor in_frames, t_frames;
      if (caches.size() == 1) {
        std::vector<int64_t> in_slots, t_slots;
        for (std::size_t k = lo; k < hi; ++k) {
          const int first = order[k].second;
          for (int t = 0; t < L; ++t) in_slots.push_back(caches[0].slot[first + t]);
          for (int t = W - 1; t < L; ++t) t_slots.push_back(caches[0].slot[first + t + P]);
        }
        in_frames = caches[0].inputs.index_select(0, torch::tensor(in_slots, torch::kInt64));
        t_frames = caches[0].targets.index_select(0, torch::tensor(t_slots, torch::kInt64));
      } else {
        std::vector<torch::Tensor> ins, ts;
        for (std::size_t k = lo; k < hi; ++k) {
          const FrameCache& c = caches[order[k].first];
          const int first = order[k].second;
          std::vector<int64_t> in_slots, t_slots;
          for (int t = 0; t < L; ++t) in_slots.push_back(c.slot[first + t]);
          for (int t = W - 1; t < L; ++t) t_slots.push_back(c.slot[first + t + P]);
          ins.push_back(c.inputs.index_select(0, torch::tensor(in_slots, torch::kInt64)));
          ts.push_back(c.targets.index_select(0, torch::tensor(t_slots, torch::kInt64)));
        }
        in_frames = torch::cat(ins);
        t_frames = torch::cat(ts);
      }
      const auto x = standardise(in_frames, mi.geometry.standardisation, m.device)
                         .view({B, L, 3, mi.spec.input_height_px, mi.spec.input_width_px});
      const auto y = t_frames.to(torch::kInt64).to(m.device);
      optimizer.zero_grad();
      const auto loss = weighted_cross_entropy(m.net->forward_sequence(x, W - 1), y);
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      ++batches_done;
      char extra[160];
      std::snprintf(extra, sizeof extra, "epoch %d/%d loss %.4f%s", epoch + 1, o.epochs,
                    loss_sum / (b + 1), last_val.c_str());
      progress.update(static_cast<double>(batches_done), extra);
    }
    er.batches = per_epoch;
    er.mean_loss = loss_sum / per_epoch;
    er.seconds = wall_seconds_since(t0);
    er.seconds_per_batch = er.seconds / per_epoch;

    Confusion val = evaluate_split(model, data, Split::validation, o.mode, 0, o.validation_frames);
    for (std::size_t d = 1; d < sets.size(); ++d) {
      const Confusion more =
          evaluate_split(model, sets[d], Split::validation, o.mode, 0, o.validation_frames);
      for (std::size_t r = 0; r < val.counts.size(); ++r)
        for (std::size_t c = 0; c < val.counts[r].size(); ++c) val.counts[r][c] += more.counts[r][c];
    }
    er.validation_pixel_accuracy = val.pixel_accuracy();
    er.validation_mean_class_accuracy = val.mean_class_accuracy();
    for (int c = 0; c < static_cast<int>(val.labels.size()); ++c)
      er.validation_class_accuracy.push_back(val.class_accuracy(c));
    char v[96];
    if (val.total() > 0)
      std::snprintf(v, sizeof v, " | val acc %.4f, mean class %.4f", er.validation_pixel_accuracy,
                    er.validation_mean_class_accuracy);
    else
      std::snprintf(v, sizeof v, " | no validation windows");
    last_val = v;
    report.epochs.push_back(er);
    info("epoch " + std::to_string(er.epoch) + "/" + std::to_string(o.epochs) + ": loss " +
         config::format_double(er.mean_loss) + v + ", " + config::format_double(er.seconds) + " s");

    // Model file and checkpoint after every epoch: a stopped run loses at most one epoch.
    json history = json::array();
    for (const auto& e : report.epochs) history.push_back(epoch_json(e));
    json training = options_json(o, data, data_frames, mi.spec);
    training["epochs_done"] = er.epoch;
    training["history"] = history;
    training["parameters"] = report.parameters;
    mi.training_json = training.dump();
    model.set_info(mi);
    model.save(o.out_path);
    json header = {{"options", options_json(o, data, data_frames, mi.spec)}, {"history", history}};
    torch::serialize::OutputArchive oa;
    optimizer.save(oa);
    std::ostringstream os;
    oa.save_to(os);
    const std::string bytes = std::string(kCheckpointMagic) + blob(header.dump()) +
                              blob(weights_to_bytes(m.net)) + blob(os.str());
    io::write_file_atomic(report.checkpoint_path, bytes);
  }
  progress.finish();
  return report;
}

}  // namespace sortsim::gridsort
