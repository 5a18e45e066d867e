#include "info_json.hpp"

#include <stdexcept>

namespace sortsim::gridsort {

const json& field(const json& j, const char* key, const std::string& what) {
  auto it = j.find(key);
  if (it == j.end()) throw std::runtime_error(what + ": field '" + key + "' is missing");
  return *it;
}

namespace {
template <class T>
T get(const json& j, const char* key, const std::string& what) {
  try {
    return field(j, key, what).get<T>();
  } catch (const json::exception& e) {
    throw std::runtime_error(what + ": field '" + key + "' has the wrong type (" + e.what() + ")");
  }
}
}  // namespace

json to_json(const ImageGeometry& g) {
  return {{"width_px", g.width_px}, {"height_px", g.height_px}, {"x_first", g.x_first},
          {"x_last", g.x_last},     {"y_first", g.y_first},     {"y_last", g.y_last}};
}

ImageGeometry image_geometry_from_json(const json& j) {
  const std::string w = "image geometry";
  ImageGeometry g;
  g.width_px = get<int>(j, "width_px", w);
  g.height_px = get<int>(j, "height_px", w);
  g.x_first = get<double>(j, "x_first", w);
  g.x_last = get<double>(j, "x_last", w);
  g.y_first = get<double>(j, "y_first", w);
  g.y_last = get<double>(j, "y_last", w);
  return g;
}

json to_json(const ImageSplit& s) {
  return {{"input_fraction", s.input_fraction},
          {"gap_fraction", s.gap_fraction},
          {"target_fraction", s.target_fraction}};
}

ImageSplit image_split_from_json(const json& j) {
  const std::string w = "image split";
  return {get<double>(j, "input_fraction", w), get<double>(j, "gap_fraction", w),
          get<double>(j, "target_fraction", w)};
}

json to_json(const SplitRows& r) {
  return {{"height_px", r.height_px},       {"input_begin", r.input_begin},
          {"input_end", r.input_end},       {"target_begin", r.target_begin},
          {"target_end", r.target_end},     {"virtual_nozzle_row", r.virtual_nozzle_row()}};
}

SplitRows split_rows_from_json(const json& j) {
  const std::string w = "image rows";
  SplitRows r;
  r.height_px = get<int>(j, "height_px", w);
  r.input_begin = get<int>(j, "input_begin", w);
  r.input_end = get<int>(j, "input_end", w);
  r.target_begin = get<int>(j, "target_begin", w);
  r.target_end = get<int>(j, "target_end", w);
  return r;
}

json to_json(const Standardisation& s) { return {{"mean", s.mean}, {"variance", s.variance}}; }

Standardisation standardisation_from_json(const json& j) {
  const std::string w = "standardisation";
  Standardisation s;
  s.mean = get<std::array<double, 3>>(j, "mean", w);
  s.variance = get<std::array<double, 3>>(j, "variance", w);
  return s;
}

json to_json(const DatasetInfo& i) {
  json j;
  j["format"] = "sortsim-gridsort-dataset";
  j["format_version"] = i.format_version;
  j["source"] = i.source;
  j["source_path"] = i.source_path;
  j["targets"] = i.targets;
  j["command"] = i.command;
  j["input_frames"] = i.input_frames;
  j["horizon_frames"] = i.horizon_frames;
  j["image_split"] = to_json(i.image_split);
  j["rows"] = to_json(i.rows);
  j["split_fractions"] = i.split_fractions;
  j["split_blocks"] = i.split_blocks;
  j["image"] = to_json(i.image);
  j["frame_interval_s"] = i.frame_interval;
  j["belt_speed_m_per_s"] = i.belt_speed;
  j["mass_flow_kg_per_s"] = i.mass_flow;
  j["nozzle_line_x_m"] = i.nozzle_line_x;
  j["class_names"] = i.class_names;
  j["class_eject"] = i.class_eject;
  j["seed"] = i.seed;
  j["frame_count"] = i.frame_count;
  j["standardisation"] = to_json(i.standardisation);
  j["target_pixels"] = i.target_pixels;
  return j;
}

DatasetInfo dataset_info_from_json(const json& j, const std::string& what) {
  DatasetInfo i;
  if (j.value("format", std::string()) != "sortsim-gridsort-dataset")
    throw std::runtime_error(what + ": not a sortsim GridSort data set (no 'format' field)");
  i.format_version = get<int>(j, "format_version", what);
  if (i.format_version != 1)
    throw std::runtime_error(what + ": data set format version " +
                             std::to_string(i.format_version) + " is not supported (expected 1)");
  try {
    i.source = get<std::string>(j, "source", what);
    i.source_path = get<std::string>(j, "source_path", what);
    i.targets = get<std::string>(j, "targets", what);
    i.command = j.value("command", std::string());
    i.input_frames = get<int>(j, "input_frames", what);
    i.horizon_frames = get<int>(j, "horizon_frames", what);
    i.image_split = image_split_from_json(field(j, "image_split", what));
    i.rows = split_rows_from_json(field(j, "rows", what));
    i.split_fractions = get<std::array<double, 3>>(j, "split_fractions", what);
    i.split_blocks = get<int>(j, "split_blocks", what);
    i.image = image_geometry_from_json(field(j, "image", what));
    i.frame_interval = get<double>(j, "frame_interval_s", what);
    i.belt_speed = get<double>(j, "belt_speed_m_per_s", what);
    i.mass_flow = j.value("mass_flow_kg_per_s", 0.0);  // absent in data sets before 2026-12-23
    i.nozzle_line_x = get<double>(j, "nozzle_line_x_m", what);
    i.class_names = get<std::vector<std::string>>(j, "class_names", what);
    i.class_eject = get<std::vector<bool>>(j, "class_eject", what);
    i.seed = get<std::uint64_t>(j, "seed", what);
    i.frame_count = get<long long>(j, "frame_count", what);
    i.standardisation = standardisation_from_json(field(j, "standardisation", what));
    i.target_pixels = get<std::vector<long long>>(j, "target_pixels", what);
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    throw std::runtime_error(m.rfind(what, 0) == 0 ? m : what + ": " + m);
  }
  return i;
}

namespace {
json layers_to_json(const std::vector<LayerSpec>& v) {
  json a = json::array();
  for (const auto& l : v)
    a.push_back({{"out_channels", l.out_channels},
                 {"kernel", l.kernel},
                 {"stride_rows", l.stride_rows},
                 {"stride_cols", l.stride_cols}});
  return a;
}
std::vector<LayerSpec> layers_from_json(const json& a, const std::string& what) {
  std::vector<LayerSpec> v;
  if (!a.is_array()) throw std::runtime_error(what + ": layer list is not an array");
  for (const auto& l : a)
    v.push_back({get<int>(l, "out_channels", what), get<int>(l, "kernel", what),
                 get<int>(l, "stride_rows", what), get<int>(l, "stride_cols", what)});
  return v;
}
}  // namespace

json to_json(const ModelSpec& s) {
  return {{"preset", s.preset},
          {"input_height_px", s.input_height_px},
          {"input_width_px", s.input_width_px},
          {"input_channels", s.input_channels},
          {"encoder", layers_to_json(s.encoder)},
          {"lstm_layers", s.lstm_layers},
          {"lstm_filters", s.lstm_filters},
          {"lstm_kernel", s.lstm_kernel},
          {"decoder", layers_to_json(s.decoder)},
          {"output_height_px", s.output_height_px},
          {"output_width_px", s.output_width_px},
          {"classes", s.classes}};
}

ModelSpec model_spec_from_json(const json& j, const std::string& what) {
  ModelSpec s;
  s.preset = get<std::string>(j, "preset", what);
  s.input_height_px = get<int>(j, "input_height_px", what);
  s.input_width_px = get<int>(j, "input_width_px", what);
  s.input_channels = get<int>(j, "input_channels", what);
  s.encoder = layers_from_json(field(j, "encoder", what), what);
  s.lstm_layers = get<int>(j, "lstm_layers", what);
  s.lstm_filters = get<int>(j, "lstm_filters", what);
  s.lstm_kernel = get<int>(j, "lstm_kernel", what);
  s.decoder = layers_from_json(field(j, "decoder", what), what);
  s.output_height_px = get<int>(j, "output_height_px", what);
  s.output_width_px = get<int>(j, "output_width_px", what);
  s.classes = get<int>(j, "classes", what);
  return s;
}

json to_json(const ModelInfo& m) {
  const auto& g = m.geometry;
  json geo = {{"image", to_json(g.image)},
              {"image_split", to_json(g.image_split)},
              {"rows", to_json(g.rows)},
              {"input_frames", g.input_frames},
              {"horizon_frames", g.horizon_frames},
              {"frame_interval_s", g.frame_interval},
              {"belt_speed_m_per_s", g.belt_speed},
              {"mass_flow_kg_per_s", g.mass_flow},
              {"mass_flow_range_kg_per_s", {g.mass_flow_min, g.mass_flow_max}},
              {"class_names", g.class_names},
              {"class_eject", g.class_eject},
              {"standardisation", to_json(g.standardisation)},
              {"input_end_to_nozzle_m", g.input_end_to_nozzle_m()}};
  json training = json::parse(m.training_json.empty() ? "{}" : m.training_json);
  return {{"format", "sortsim-gridsort-model"},
          {"format_version", 1},
          {"spec", to_json(m.spec)},
          {"parameters", parameter_count(m.spec)},
          {"geometry", geo},
          {"trained_for", run_mode_name(m.trained_for)},
          {"warmup_frames", m.warmup_frames},
          {"training", training}};
}

ModelInfo model_info_from_json(const json& j, const std::string& what) {
  if (j.value("format", std::string()) != "sortsim-gridsort-model")
    throw std::runtime_error(what + ": not a sortsim GridSort model");
  if (get<int>(j, "format_version", what) != 1)
    throw std::runtime_error(what + ": model format version is not supported (expected 1)");
  ModelInfo m;
  m.spec = model_spec_from_json(field(j, "spec", what), what);
  const json& g = field(j, "geometry", what);
  m.geometry.image = image_geometry_from_json(field(g, "image", what));
  m.geometry.image_split = image_split_from_json(field(g, "image_split", what));
  m.geometry.rows = split_rows_from_json(field(g, "rows", what));
  m.geometry.input_frames = get<int>(g, "input_frames", what);
  m.geometry.horizon_frames = get<int>(g, "horizon_frames", what);
  m.geometry.frame_interval = get<double>(g, "frame_interval_s", what);
  m.geometry.belt_speed = get<double>(g, "belt_speed_m_per_s", what);
  m.geometry.mass_flow = g.value("mass_flow_kg_per_s", 0.0);  // absent in models before 2026-12-23
  m.geometry.mass_flow_min = m.geometry.mass_flow_max = m.geometry.mass_flow;
  if (g.contains("mass_flow_range_kg_per_s")) {  // absent in models before 2026-12-24
    const auto r = get<std::vector<double>>(g, "mass_flow_range_kg_per_s", what);
    if (r.size() != 2 || r[0] > r[1])
      throw std::runtime_error(what + ": geometry.mass_flow_range_kg_per_s: expected [lowest, highest]");
    m.geometry.mass_flow_min = r[0];
    m.geometry.mass_flow_max = r[1];
  }
  m.geometry.class_names = get<std::vector<std::string>>(g, "class_names", what);
  m.geometry.class_eject = get<std::vector<bool>>(g, "class_eject", what);
  m.geometry.standardisation = standardisation_from_json(field(g, "standardisation", what));
  m.trained_for = run_mode(get<std::string>(j, "trained_for", what));
  m.warmup_frames = get<int>(j, "warmup_frames", what);
  m.training_json = j.contains("training") ? j["training"].dump() : "{}";
  return m;
}

}  // namespace sortsim::gridsort
