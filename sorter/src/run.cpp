// sortsim run: the loop that joins everything. Every DEM step; at every camera sample the nozzle
// line and trajectories are watched and the valves advanced; at every camera frame the algorithm
// sees the image and commands nozzles; VTK frames and checkpoints at their intervals.
#include "sortsim/sorter/run.hpp"

#include "run_outputs.hpp"
#include "simulation.hpp"

#include "sortsim/core/io.hpp"
#include "sortsim/core/vtk_output.hpp"
#include "sortsim/dem/output.hpp"
#include "sortsim/render/scene_camera.hpp"
#include "sortsim/render/writers.hpp"
#include "sortsim/sorter/algorithm_loop.hpp"
#include "sortsim/sorter/scenario_settings.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/core/utility.hpp>

#include <chrono>
#include <cmath>
#include <ctime>
#include <csignal>
#include <filesystem>
#include <limits>

namespace sortsim::sorter {

namespace fs = std::filesystem;

namespace {

// "SORTSIM" and the format's digit, bumped when the layout changes, so that an older checkpoint is
// refused by its format rather than misread.
constexpr std::uint64_t kCheckpointMagicStem = 0x534F525453494D00ull;  // "SORTSIM\0"
constexpr int kCheckpointFormat = 7;  // 6: before algorithm.plan_blocking;
                                      // 5: before the jet source of the exit's width and ideal's
                                      // blocking plan; 4: before the algorithm's latency queue and frame times;
                                      // 3: before the air's pressure history; 2: before the wall times
constexpr std::uint64_t kCheckpointMagic = kCheckpointMagicStem + '0' + kCheckpointFormat;

std::string default_out_dir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + buf;
}

config::Scenario load_scenario(const RunOptions& o) {
  const std::string path = o.scenario_path.empty() ? "scenarios/demo.yaml" : o.scenario_path;
  config::Scenario s = config::Scenario::load(path);
  for (const auto& a : o.overrides) s.set(a);
  if (o.seed) s.set("seed=" + std::to_string(*o.seed));
  if (o.duration) s.set("duration=" + config::format_double(*o.duration));
  if (!o.algorithm.empty()) s.set("algorithm.name=" + o.algorithm);
  if (o.camera_frames) s.set("camera.write_frames=true");
  if (o.camera_video) s.set("camera.write_video=true");
  if (o.scene_video) s.set("scene_camera.write_video=true");
  return s;
}

// Everything of a run that lives between its start and its end, in one place for checkpoints.
class Run {
 public:
  // Reads and checks everything and builds the simulation; writes nothing.
  explicit Run(config::Scenario& scenario)
      : settings_(read_scenario_settings(scenario)), sim_(settings_, timers_), recorder_(sim_),
        algorithm_loop_(settings_.algorithm_latency, sim_.frame_interval()) {
    // OpenCV's own pool (TBB workers) off: its workers spin beside the OpenMP team that the air,
    // the DEM and LibTorch share, and on two cores each wake-up preempts one of the team. S2's
    // first 1 s with GridSort: 5,442 involuntary context switches against 23,706, frame time p99
    // 5.5 against 6.4 ms, the same commands (docs/performance.md, 2026-12-24).
    cv::setNumThreads(0);
    AlgorithmContext ctx;
    ctx.machine = &sim_.machine();
    ctx.image = sim_.image();
    ctx.frame_interval = sim_.frame_interval();
    ctx.mass_flow = settings_.dem.feeder.mass_flow;
    ctx.scenario_dir = fs::path(scenario.file()).parent_path().string();
    ctx.class_eject = settings_.class_eject;
    ctx.class_names = settings_.class_names;
    ctx.blocking_time = settings_.valves.blocking_time;
    ctx.overlap_joins = settings_.valves.command_rule != coupling::ValveSettings::CommandRule::drop;
    if (settings_.algorithm_plan_blocking && ctx.overlap_joins)
      algorithm_loop_.plan_around_blocking(ctx.blocking_time);
    algorithm_ = AlgorithmRegistry::get(settings_.algorithm)
                     .create(ctx, algorithm_section(scenario, settings_.algorithm));
    scenario.check_unknown_keys();
    // Frames kept for the report, evenly over the time the feed passes the camera: it arrives
    // after sliding down the chute (at about half the belt speed) and riding the belt to the view.
    const MachineSpec& m = settings_.machine;
    const double arrival = m.chute.length / (0.5 * m.belt.speed) +
                           (sim_.machine().fov_end_x() - m.chute.end_x) / m.belt.speed;
    for (int k = 1; k <= settings_.output.camera_samples; ++k) {
      const double t = arrival + settings_.duration * k / (settings_.output.camera_samples + 1);
      sample_frames_.push_back(static_cast<long long>(t / sim_.frame_interval()));
    }
    next_vtk_ = 0.0;
    next_checkpoint_ = settings_.output.checkpoint_interval;
  }

  const ScenarioSettings& settings() const { return settings_; }

  // Opens the outputs in `out_dir` (which exists); writes the resolved scenario unless resuming.
  void open_outputs(const std::string& out_dir, const config::Scenario& scenario, bool resuming) {
    out_ = out_dir;
    if (!resuming) io::write_file_atomic(out_ + "/scenario.resolved.yaml", scenario.to_yaml());
    if (settings_.output.vtk_interval > 0) {
      fs::create_directories(out_ + "/vtk");
      vtk_ = dem::VtkSeries(out_ + "/vtk");
      if (sim_.coupling().enabled()) jets_vtk_ = vtk::Series(out_ + "/vtk/jets.pvd");
      // One file that opens the whole scene in ParaView: particles, walls and jets as parts of
      // each time step (the air has its own series, air/air.pvd, at its own interval).
      scene_vtk_ = vtk::Series(out_ + "/run.pvd");
    }
    camera_out_ = std::make_unique<render::CameraOutput>(out_ + "/camera", settings_.render.camera);
    if (settings_.render.scene.write_video) {
      scene_camera_ = std::make_unique<render::SceneCamera>(
          settings_.render,
          render::walls_from_parts(sim_.machine().parts(), settings_.render.camera.belt, true));
      scene_video_ = std::make_unique<render::VideoFile>(
          out_ + "/scene" + render::video_extension(settings_.render.camera.video_codec),
          settings_.render.camera.video_codec, settings_.render.scene.video_fps,
          scene_camera_->width_px(), scene_camera_->height_px());
    }
  }

  void load_checkpoint(const std::string& path) {
    const std::string bytes = io::read_file(path);
    ArchiveReader in(std::vector<char>(bytes.begin(), bytes.end()));
    const auto magic = in.read<std::uint64_t>();
    const int format = static_cast<int>(magic & 0xFF) - '0';
    if ((magic & ~std::uint64_t{0xFF}) == kCheckpointMagicStem && format >= 0 && format < kCheckpointFormat)
      throw std::runtime_error("'" + path + "' is a checkpoint of an older sortsim (format " + std::to_string(format) +
                               "; this one reads format " + std::to_string(kCheckpointFormat) +
                               "): resume it with the version that wrote it");
    if (magic != kCheckpointMagic)
      throw std::runtime_error("'" + path + "' is not a checkpoint of this sortsim version (or not a checkpoint at all)");
    sim_.load_state(in);
    algorithm_->load_state(in);
    algorithm_loop_.load_state(in);
    recorder_.load_state(in);
    vtk_.load_state(in);
    jets_vtk_.load_entries(in);
    scene_vtk_.load_entries(in);
    in.read(next_vtk_);
    in.read(next_checkpoint_);
    in.read(frames_);
    // The wall time spent up to the checkpoint, so that results.json covers the whole run (work
    // redone after a kill, between the checkpoint and the kill, is not counted twice).
    in.read(wall_before_);
    const auto parts = in.read<std::uint64_t>();
    for (std::uint64_t i = 0; i < parts; ++i) {
      const auto name = in.read<std::string>();
      timers_.add(name, in.read<double>());
    }
    info("resumed at t = " + config::format_double(sim_.time()) + " s");
  }

  void save_checkpoint(const std::string& folder = "checkpoint") {
    ArchiveWriter out;
    out.write(kCheckpointMagic);
    sim_.save_state(out);
    algorithm_->save_state(out);
    algorithm_loop_.save_state(out);
    recorder_.save_state(out);
    vtk_.save_state(out);
    jets_vtk_.save_entries(out);
    scene_vtk_.save_entries(out);
    out.write(next_vtk_);
    out.write(next_checkpoint_);
    out.write(frames_);
    out.write(wall_before_ + wall_seconds_since(start_));
    out.write<std::uint64_t>(timers_.all().size());
    for (const auto& [name, seconds] : timers_.all()) {
      out.write(name);
      out.write(seconds);
    }
    fs::create_directories(out_ + "/" + folder);
    const auto& b = out.bytes();
    io::write_file_atomic(out_ + "/" + folder + "/state.bin", std::string(b.begin(), b.end()));
  }

  // Leaves the state for inspection (a checkpoint in OUT/blowup/, particles as VTK) and stops.
  [[noreturn]] void stop_blown_up(const std::string& problem) {
    std::string dump = out_ + "/blowup";
    try {
      save_checkpoint("blowup");
      fs::create_directories(dump + "/vtk");
      dem::VtkSeries(dump + "/vtk").write(sim_.world());
    } catch (const std::exception& e) {
      dump += " (incomplete: " + std::string(e.what()) + ")";
    }
    throw std::runtime_error("run stopped, " + problem + ". State dump: " + dump +
                             " (state.bin: `sortsim run --resume` format; vtk/: the particles)");
  }

  // False when stopped by request_stop(), after writing a checkpoint.
  bool loop() {
    Progress progress("run " + settings_.name, sim_.end_time(), 1.0, sim_.time());
    const bool labels = settings_.render.camera.labels && camera_out_->active();
    // After any checkpoint is loaded, so that a resumed run appends to the air's log and series.
    sim_.open_air_output(out_ + "/air");
    double next_check = sim_.time() + settings_.safety.check_interval;
    while (!sim_.finished()) {
      sim_.step();
      if (sim_.time() >= next_check) {
        next_check += settings_.safety.check_interval;
        if (const std::string problem = sim_.check_health(); !problem.empty()) stop_blown_up(problem);
      }
      if (sim_.at_sample()) on_sample(labels);
      if (settings_.output.vtk_interval > 0 && sim_.time() >= next_vtk_ - 1e-12) {
        ScopedTimer t(timers_, "output");
        vtk_.write(sim_.world());
        scene_vtk_.add(sim_.time(), "vtk/" + vtk_.last_spheres_file(), 0);
        scene_vtk_.add(sim_.time(), "vtk/" + vtk_.last_walls_file(), 1);
        if (jets_vtk_.active()) {
          // The jets beside the particles: exit, axis, valve opening, velocity, momentum flux.
          char name[32];
          std::snprintf(name, sizeof name, "jets_%06d.vtp", vtk_.frames() - 1);
          sim_.coupling().write_jets_vtp(out_ + "/vtk/" + name);
          jets_vtk_.add(sim_.time(), name);
          scene_vtk_.add(sim_.time(), std::string("vtk/") + name, 2);
        }
        next_vtk_ += settings_.output.vtk_interval;
      }
      if (settings_.output.checkpoint_interval > 0 && sim_.time() >= next_checkpoint_ - 1e-12) {
        next_checkpoint_ += settings_.output.checkpoint_interval;
        ScopedTimer t(timers_, "output");
        save_checkpoint();
      }
      progress.update(sim_.time(), "t " + config::format_double(std::round(sim_.time() * 1e3) / 1e3) +
                                       " s, " + std::to_string(sim_.world().particle_count()) +
                                       " particles,");
      if (stop_requested()) {
        ScopedTimer t(timers_, "output");
        save_checkpoint();
        progress.finish("(stopped at " + config::format_double(sim_.time()) + " s, checkpoint written)");
        return false;
      }
    }
    progress.finish("(" + config::format_double(sim_.time()) + " s simulated)");
    return true;
  }
  double time() const { return sim_.time(); }

  void on_sample(bool labels) {
    sim_.update_valves();
    {
      ScopedTimer t(timers_, "sorter");
      recorder_.sample(sim_);
      if (algorithm_loop_.latency() > 0.0) deliver_commands();
    }
    if (scene_camera_ && sim_.sample_index() % settings_.render.scene.frame_every == 0) {
      ScopedTimer t(timers_, "render");
      render_scene_frame();
    }
    if (!sim_.at_frame()) return;
    sim_.render_frame(frame_, labels);
    ++frames_;
    camera_out_->write(frame_);
    if (std::find(sample_frames_.begin(), sample_frames_.end(), frame_.index) != sample_frames_.end())
      write_sample(frame_);
    ScopedTimer t(timers_, "sorter");
    Frame f;
    f.rgb = frame_.rgb;
    f.time = frame_.time;
    f.index = frame_.index;
    if (algorithm_->needs_truth()) {
      sim_.truth(truth_);
      f.truth = &truth_;
    }
    algorithm_loop_.process(*algorithm_, f);
    if (algorithm_loop_.latency() == 0.0) deliver_commands();
  }

  // The commands whose latency has passed go to the nozzle controller now.
  void deliver_commands() {
    for (const Activation& a : algorithm_loop_.due(sim_.time())) {
      const auto status = sim_.controller().command({a.nozzle, a.start_time, a.duration}, sim_.time());
      recorder_.command(sim_.time(), a, status);
    }
  }

  void render_scene_frame() {
    std::vector<dem::SphereState> spheres;
    sim_.world().spheres(spheres);
    render::Scene scene;
    scene.time = sim_.time();
    for (const auto& s : spheres)
      scene.add_sphere(s.centre, s.radius, static_cast<long long>(s.particle_id),
                       static_cast<std::uint8_t>(s.class_index + 1),
                       static_cast<std::uint32_t>(s.particle_id));
    std::vector<render::NozzleState> nozzles;
    for (std::size_t i = 0; i < sim_.machine().nozzles().size(); ++i) {
      const Nozzle& n = sim_.machine().nozzles()[i];
      nozzles.push_back({n.exit, n.direction, n.diameter, sim_.valves().opening(static_cast<int>(i))});
    }
    scene_video_->write(scene_camera_->render(scene, nozzles));
  }

  void write_sample(const render::Frame& f) {
    const std::string dir = out_ + "/camera/samples";
    fs::create_directories(dir);
    cv::Mat bgr;
    cv::cvtColor(f.rgb, bgr, cv::COLOR_RGB2BGR);
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%06lld.png", f.index);
    const std::string path = dir + name;
    std::vector<unsigned char> png;
    cv::imencode(".png", bgr, png);
    io::write_file_atomic(path, std::string(png.begin(), png.end()));
  }

  // Wall seconds of the whole run: this process's and, when resumed, those before the checkpoint.
  std::string finish() {
    const double wall_total = wall_before_ + wall_seconds_since(start_);
    sim_.controller().retire(std::numeric_limits<double>::infinity());
    camera_out_->close();
    if (scene_video_) scene_video_->close();
    recorder_.write_particles_csv(sim_, out_ + "/particles.csv");
    recorder_.write_activations_csv(out_ + "/activations.csv");
    write_frame_times_csv(algorithm_loop_.frame_ms(), out_ + "/algorithm_frames.csv");
    recorder_.write_trajectories_csv(out_ + "/trajectories.csv", settings_.class_names);
    nlohmann::ordered_json j;
    j["scenario"] = settings_.name;
    j["algorithm"] = settings_.algorithm;
    j["seed"] = settings_.seed;
    j["simulated_s"] = sim_.time();
    const nlohmann::ordered_json eval = recorder_.evaluation(sim_);
    for (auto it = eval.begin(); it != eval.end(); ++it) j[it.key()] = it.value();
    const auto& c = sim_.controller().counts();
    j["activations"] = {{"issued", c.issued},   {"executed", c.executed}, {"blocked", c.blocked},
                        {"merged", c.merged},   {"late", c.late},         {"invalid", c.invalid}};
    j["wall_s"] = {{"total", wall_total},
                   {"before_resume", wall_before_},
                   {"dem", timers_.get("dem")},
                   {"cfd", timers_.get("cfd")},
                   {"coupling", timers_.get("coupling")},
                   {"render", timers_.get("render")},
                   {"sorter", timers_.get("sorter")},
                   {"output", timers_.get("output")}};
    {
      // The DEM's share by phase, this process only (a resumed run starts these at zero).
      const dem::StepCost dc = sim_.world().cost();
      j["dem_parts"] = {{"neighbour_lists_s", dc.neighbour_s}, {"pair_forces_s", dc.pair_forces_s},
                        {"wall_forces_s", dc.wall_forces_s},   {"integration_s", dc.integration_s},
                        {"feeder_s", dc.feeder_s},             {"steps", dc.steps},
                        {"rebuilds", dc.rebuilds}};
    }
    j["frames"] = frames_;
    if (sim_.coupling().enabled()) {
      const auto& cs = sim_.coupling().stats();
      const auto& jet = sim_.coupling().effective_jet();
      nlohmann::ordered_json air = {{"coupling_intervals", cs.intervals},
                                    {"jet_thrust_n", jet.thrust},
                                    {"jet_mass_flow_kg_s", jet.mass_flow},
                                    {"jet_effective_velocity_m_s", jet.velocity},
                                    {"jet_effective_diameter_m", sim_.coupling().effective_diameter()},
                                    {"max_momentum_error", cs.max_momentum_error},
                                    {"clamped_cells", cs.clamped_cells}};
      if (const cfd::FlowSolver* a = sim_.air())
        air["cells"] = static_cast<long long>(a->grid().cells(0)) * a->grid().cells(1) * a->grid().cells(2);
      j["air"] = air;
    }
    nlohmann::ordered_json stats = nlohmann::ordered_json::object();
    for (const auto& [k, v] : algorithm_->statistics()) stats[k] = v;
    for (const auto& [k, v] : algorithm_loop_.statistics()) stats[k] = v;
    j["algorithm_statistics"] = stats;
    const std::string text = j.dump(2);
    io::write_file_atomic(out_ + "/results.json", text + "\n");
    return text;
  }

 private:
  // First, so that the wall time includes building the simulation.
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::string out_;
  WallTimers timers_;
  ScenarioSettings settings_;
  Simulation sim_;
  RunRecorder recorder_;
  std::unique_ptr<SortingAlgorithm> algorithm_;
  AlgorithmLoop algorithm_loop_;
  dem::VtkSeries vtk_;
  vtk::Series jets_vtk_, scene_vtk_;
  std::unique_ptr<render::CameraOutput> camera_out_;
  std::unique_ptr<render::SceneCamera> scene_camera_;
  std::unique_ptr<render::VideoFile> scene_video_;
  render::Frame frame_;
  std::vector<TrueParticle> truth_;
  std::vector<long long> sample_frames_;
  double next_vtk_ = 0.0, next_checkpoint_ = 0.0;
  long long frames_ = 0;
  double wall_before_ = 0.0;
};

}  // namespace

namespace {
volatile std::sig_atomic_t stop_flag = 0;
}  // namespace

void request_stop() { stop_flag = 1; }
bool stop_requested() { return stop_flag != 0; }

RunSummary run_scenario(const RunOptions& o) {
  RunSummary summary;
  if (!o.resume_dir.empty()) {
    // The folder's own resolved scenario is the run's definition; other options would change it.
    if (!o.scenario_path.empty() || !o.overrides.empty() || o.seed || o.duration ||
        !o.algorithm.empty())
      throw std::invalid_argument("--resume continues a run exactly as it was started: give no "
                                  "scenario, --set, --seed, --duration or --algorithm with it");
    const std::string resolved = o.resume_dir + "/scenario.resolved.yaml";
    if (!fs::exists(resolved))
      throw std::runtime_error("cannot resume '" + o.resume_dir + "': it holds no scenario.resolved.yaml");
    config::Scenario scenario = config::Scenario::load(resolved);
    summary.out_dir = o.resume_dir;
    if (fs::exists(o.resume_dir + "/results.json") && !fs::exists(o.resume_dir + "/checkpoint/state.bin")) {
      summary.results_json = io::read_file(o.resume_dir + "/results.json");
      summary.completed = true;
      return summary;
    }
    Run run(scenario);
    run.open_outputs(o.resume_dir, scenario, true);
    const std::string ckpt = o.resume_dir + "/checkpoint/state.bin";
    if (fs::exists(ckpt))
      run.load_checkpoint(ckpt);
    else
      info("no checkpoint in " + o.resume_dir + ": starting from the beginning");
    if (!run.loop()) {
      summary.interrupted = true;
      summary.stopped_at = run.time();
      return summary;
    }
    summary.results_json = run.finish();
    fs::remove_all(o.resume_dir + "/checkpoint");
    summary.completed = true;
    return summary;
  }
  config::Scenario scenario = load_scenario(o);
  // Everything is read and checked before the disk is touched: a bad scenario leaves no folder.
  Run run(scenario);
  summary.out_dir = o.out_dir.empty() ? default_out_dir(run.settings().name) : o.out_dir;
  io::prepare_output_dir(summary.out_dir, o.force);
  run.open_outputs(summary.out_dir, scenario, false);
  if (!run.loop()) {
    summary.interrupted = true;
    summary.stopped_at = run.time();
    return summary;
  }
  summary.results_json = run.finish();
  fs::remove_all(summary.out_dir + "/checkpoint");
  summary.completed = true;
  return summary;
}

}  // namespace sortsim::sorter
