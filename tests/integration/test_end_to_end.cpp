// The whole program on a short piece of the demo: feed, DEM, camera, predictive tracking, valves, air
// jets, hoppers. One uninterrupted run is checked for what a sorter must do (brick blown into the
// reject hopper, sand-lime brick kept, every particle accounted for); a second run of the same
// scenario and seed is killed with SIGKILL after its first checkpoint and resumed, and must end with
// the same results and the same particles.csv byte for byte.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace {

const std::string kProgram = SORTSIM_PROGRAM;
const std::string kSource = SORTSIM_SOURCE_DIR;
// 0.25 s of feeding (about 100 particles), a checkpoint every 0.2 s of simulated time, the air on
// 6 mm cells instead of 4 (a third of the cost; the jets are 7.5 mm wide then) to keep the suite short.
const std::string kArgs = " run " + kSource + "/scenarios/demo.yaml --duration 0.25 --seed 5" +
                          " --set output.checkpoint_interval=0.2 --set output.vtk_interval=0.1" +
                          " --set air.grid.cell_size=0.006";

std::string read(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("sortsim_e2e_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

class IntegrationEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    full_ = scratch("full");
    const std::string cmd = "OMP_NUM_THREADS=2 " + kProgram + " -q" + kArgs + " --out " + full_.string() + " > " +
                            full_.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read(full_.string() + ".log");
  }
  static fs::path full_;
};
fs::path IntegrationEndToEnd::full_;

// One test (ctest runs each in its own process): the uninterrupted run is made once.
TEST_F(IntegrationEndToEnd, SortsAndAKilledRunResumesExactly) {
  const auto r = nlohmann::json::parse(read((full_ / "results.json").string()));
  const auto& c = r["counts"];
  const long inserted = r["particles_inserted"];
  EXPECT_GT(inserted, 50);
  EXPECT_EQ(r["in_flight_at_end"].get<long>(), 0);
  EXPECT_EQ(c["tp"].get<long>() + c["fn"].get<long>() + c["tn"].get<long>() + c["fp"].get<long>() +
                c["lost"].get<long>(),
            inserted);
  // Paper, Table 2 (S1, predictive tracking): TNR 0.982, TPR 0.937. On ~100 particles one mistake is
  // a few per cent, so the bar here is lower than the demo's 0.9.
  EXPECT_GE(r["tnr"].get<double>(), 0.8) << r.dump();
  EXPECT_GE(r["tpr"].get<double>(), 0.8) << r.dump();
  EXPECT_GT(r["activations"]["executed"].get<long>(), 0);
  // Every particle to eject that was kept has one cause.
  {
    const auto& m = r["missed_ejections"];
    EXPECT_EQ(m["particles"].get<long>(), c["fp"].get<long>()) << m.dump();
    long causes = 0;
    for (const char* k : {"valve_open_not_carried", "command_dropped_by_valve_rule", "command_mistimed",
                          "only_neighbour_fired", "no_command", "never_crossed_nozzle_line"})
      causes += m.at(k).get<long>();
    EXPECT_EQ(causes, m["particles"].get<long>()) << m.dump();
  }
  // Every algorithm's frames are timed by the loop: mean, 99th percentile, frames over the budget.
  const auto& as = r["algorithm_statistics"];
  for (const char* k : {"frame_ms_mean", "frame_ms_p50", "frame_ms_p90", "frame_ms_p99", "frame_ms_max",
                        "late_frames", "latency_ms"})
    EXPECT_TRUE(as.contains(k)) << k << " missing in " << as.dump();
  EXPECT_GT(as["frame_ms_mean"].get<double>(), 0.0);
  EXPECT_LE(as["frame_ms_p99"].get<double>(), as["frame_ms_max"].get<double>());
  EXPECT_LE(as["late_frames"].get<double>(), r["frames"].get<double>());
  EXPECT_EQ(as["latency_ms"].get<double>(), 0.0);
  // The air ran and the jets carried the nozzles' thrust.
  ASSERT_TRUE(r.contains("air"));
  EXPECT_GT(r["air"]["coupling_intervals"].get<long>(), 0);
  EXPECT_LT(r["air"]["max_momentum_error"].get<double>(), 1e-9);
  for (const char* f : {"scenario.resolved.yaml", "particles.csv", "activations.csv", "vtk/spheres.pvd", "vtk/walls.pvd", "vtk/jets.pvd",
                        "air/air_log.csv"})
    EXPECT_TRUE(fs::exists(full_ / f)) << f;
  EXPECT_FALSE(fs::exists(full_ / "checkpoint")) << "a finished run keeps no checkpoint";
  // Every processed frame's time, one line each: as many as the frames the algorithm saw.
  {
    std::ifstream in(full_ / "algorithm_frames.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "frame,frame_ms");
    long rows = 0;
    double max_ms = 0.0;
    while (std::getline(in, line)) {
      const auto comma = line.find(',');
      ASSERT_NE(comma, std::string::npos) << line;
      EXPECT_EQ(std::stol(line.substr(0, comma)), rows);
      max_ms = std::max(max_ms, std::stod(line.substr(comma + 1)));
      ++rows;
    }
    EXPECT_EQ(rows, r["frames"].get<long>());
    EXPECT_NEAR(max_ms, as["frame_ms_max"].get<double>(), 1e-3);
  }
  // The air's log: steps of coupling.idle_interval (5 ms) before the first particle reaches the air,
  // and jet steps convected in sub-steps (air.time_step.advection_cfl), only in part of the box
  // (air.time_step.local_substeps: the share of the faces that took them, in (0, 1)).
  {
    std::ifstream in(full_ / "air/air_log.csv");
    std::string line;
    std::getline(in, line);
    ASSERT_NE(line.find(",advection_substeps,momentum_s,pressure_s,substep_region"), std::string::npos) << line;
    int idle = 0, substepped = 0, local = 0;
    while (std::getline(in, line)) {
      std::vector<std::string> field;
      std::stringstream row(line);
      for (std::string f; std::getline(row, f, ',');) field.push_back(f);
      ASSERT_EQ(field.size(), 13u) << line;
      if (std::fabs(std::stod(field[2]) - 0.005) < 1e-9) ++idle;
      const double region = std::stod(field[12]);
      if (std::stoi(field[9]) > 1) {
        ++substepped;
        EXPECT_GT(region, 0.0) << line;
        EXPECT_LE(region, 1.0) << line;
        if (region < 1.0) ++local;
      } else {
        EXPECT_EQ(region, 0.0) << line;
      }
    }
    EXPECT_GT(idle, 0);
    EXPECT_GT(substepped, 0);
    EXPECT_GT(local, 0);
  }

  const fs::path cut = scratch("cut");
  const std::string log = cut.string() + ".log";
  // Start, wait for the first checkpoint (written atomically), kill -9, resume.
  const std::string start = "OMP_NUM_THREADS=2 " + kProgram + " -q" + kArgs + " --out " + cut.string() + " > " + log +
                            " 2>&1 & echo $! > " + cut.string() + ".pid";
  ASSERT_EQ(std::system(start.c_str()), 0);
  const fs::path ckpt = cut / "checkpoint" / "state.bin";
  // Kill after the third checkpoint (0.6 s simulated), not the first: the wall time carried across
  // the kill is then several times the program's start-up, which the comparison below must absorb.
  const auto t0 = std::chrono::steady_clock::now();
  int checkpoints_seen = 0;
  fs::file_time_type last_written{};
  while (checkpoints_seen < 3 && std::chrono::steady_clock::now() - t0 < std::chrono::minutes(5)) {
    std::error_code ec;
    const auto written = fs::last_write_time(ckpt, ec);  // renamed into place whole, so never half-written
    if (!ec && written != last_written) {
      last_written = written;
      ++checkpoints_seen;
    }
    if (checkpoints_seen < 3) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(checkpoints_seen, 3) << read(log);
  const double wall_to_checkpoint = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(std::system(("kill -9 $(cat " + cut.string() + ".pid)").c_str()), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(fs::exists(cut / "results.json")) << "killed too late: the run had finished";
  const std::string resume = "OMP_NUM_THREADS=2 " + kProgram + " -q run --resume " + cut.string() + " >> " + log + " 2>&1";
  const auto t_resume = std::chrono::steady_clock::now();
  ASSERT_EQ(std::system(resume.c_str()), 0) << read(log);
  const double wall_resumed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_resume).count();
  auto a = nlohmann::json::parse(read((full_ / "results.json").string()));
  auto b = nlohmann::json::parse(read((cut / "results.json").string()));
  // The wall times cover the whole run, the part before the checkpoint included (the checkpoint
  // carries them), not only the resumed process. Each process's part is bounded below by its own
  // outside clock, less room for its start-up (about 0.6 s, more under the CI's load): half of the
  // time to the checkpoint (which also holds the polling interval), 70 % of the resumed process's
  // (about 5 s), so a total without the carried part falls short by about a second. (Bounding the
  // total by both clocks at once left 0.06 s of margin in a passing run and failed once in CI.)
  const double total = b["wall_s"]["total"], before = b["wall_s"]["before_resume"];
  const std::string times = b["wall_s"].dump() + " resumed process " + std::to_string(wall_resumed) +
                            " s, checkpoint after " + std::to_string(wall_to_checkpoint) + " s";
  std::printf("wall times: %s\n", times.c_str());  // the margins, in the log of a passing run too
  EXPECT_GT(before, 0.5 * wall_to_checkpoint) << times;
  EXPECT_GT(total - before, 0.7 * wall_resumed) << times;
  // What was carried is the first process's time, which its outside clock bounds; the rest is the
  // resumed process's, which its outside clock bounds too.
  EXPECT_GT(before, 0.0) << times;
  EXPECT_LE(before, wall_to_checkpoint) << times;
  EXPECT_LE(total - before, wall_resumed) << times;
  EXPECT_EQ(a["wall_s"]["before_resume"].get<double>(), 0.0);
  // The DEM's phases: inside the DEM's time, and no more rebuilds than steps.
  const auto& dp = a["dem_parts"];
  double phases = 0.0;
  for (const char* k : {"neighbour_lists_s", "pair_forces_s", "wall_forces_s", "integration_s", "feeder_s"})
    phases += dp[k].get<double>();
  EXPECT_GT(phases, 0.0);
  EXPECT_LE(phases, 1.01 * a["wall_s"]["dem"].get<double>() + 0.01) << dp.dump();
  EXPECT_GE(dp["rebuilds"].get<long long>(), 1);
  EXPECT_LE(dp["rebuilds"].get<long long>(), dp["steps"].get<long long>());
  EXPECT_LE(b["wall_s"]["dem"].get<double>() + b["wall_s"]["cfd"].get<double>(), b["wall_s"]["total"].get<double>());
  EXPECT_EQ(a["counts"], b["counts"]);
  EXPECT_EQ(a["activations"], b["activations"]);
  EXPECT_EQ(a["tnr"], b["tnr"]);
  EXPECT_EQ(read((full_ / "particles.csv").string()), read((cut / "particles.csv").string()));
  EXPECT_EQ(read((full_ / "activations.csv").string()), read((cut / "activations.csv").string()));

  // Another thread count: sums come in another order, so the stream drifts apart bit by bit, but
  // the sort must be statistically the same: TNR and TPR within the 95 % Wald margin of their
  // difference (two independent proportions), and the feed within 5 %.
  const fs::path one = scratch("one_thread");
  const std::string cmd1 = "OMP_NUM_THREADS=1 " + kProgram + " -q" + kArgs + " --set dem.threads=1 --out " +
                           one.string() + " > " + one.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd1.c_str()), 0) << read(one.string() + ".log");
  auto o1 = nlohmann::json::parse(read((one / "results.json").string()));
  const double n_a = a["particles_inserted"], n_c = o1["particles_inserted"];
  EXPECT_NEAR(n_a, n_c, 0.05 * n_a);
  const auto margin = [](double p1, double n1, double p2, double n2) {
    return 1.96 * std::sqrt(p1 * (1 - p1) / n1 + p2 * (1 - p2) / n2) + 1.0 / std::min(n1, n2);
  };
  const auto& ca = a["counts"];
  const auto& cc = o1["counts"];
  const double neg_a = ca["tn"].get<double>() + ca["fp"].get<double>(), neg_c = cc["tn"].get<double>() + cc["fp"].get<double>();
  const double pos_a = ca["tp"].get<double>() + ca["fn"].get<double>(), pos_c = cc["tp"].get<double>() + cc["fn"].get<double>();
  EXPECT_LE(std::fabs(a["tnr"].get<double>() - o1["tnr"].get<double>()),
            margin(a["tnr"], neg_a, o1["tnr"], neg_c)) << a.dump() << "\n" << o1.dump();
  EXPECT_LE(std::fabs(a["tpr"].get<double>() - o1["tpr"].get<double>()),
            margin(a["tpr"], pos_a, o1["tpr"], pos_c)) << a.dump() << "\n" << o1.dump();
}

}  // namespace

namespace {

#ifdef SORTSIM_HAVE_GRIDSORT
// `sortsim evaluate --precision` takes auto, float32 or bfloat16; anything else is refused before the
// model or the data are read, with the option, what it takes and what it got.
TEST(IntegrationCli, EvaluateRefusesAnUnknownPrecision) {
  const fs::path out = scratch("precision");
  const std::string log = out.string() + ".log";
  const std::string cmd = kProgram + " evaluate --model " + kSource +
                          "/models/gridsort-fast-streaming.model --data " + out.string() +
                          " --precision float16 --out " + out.string() + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  const std::string text = read(log);
  for (const char* what : {"--precision", "auto, float32, bfloat16", "'float16'"})
    EXPECT_NE(text.find(what), std::string::npos) << what << " missing in: " << text;
  EXPECT_FALSE(fs::exists(out));
}
#endif

// Blow-up detection: a bound that a healthy run crosses (particles slide down the chute faster than
// 0.5 m/s) must stop the run with a message that names the time, the particle and the bound, and
// leave a state dump.
TEST(IntegrationBlowUpDetection, StopsWithTimeParticleCauseAndADump) {
  const fs::path out = scratch("blowup");
  const std::string log = out.string() + ".log";
  const std::string cmd = kProgram + " -q run " + kSource +
                          "/scenarios/demo.yaml --duration 0.3 --set safety.max_particle_speed=0.5 --out " +
                          out.string() + " > " + log + " 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string text = read(log);
  for (const char* what : {"at t = ", "particle ", "safety.max_particle_speed", "Likely cause", "State dump"})
    EXPECT_NE(text.find(what), std::string::npos) << what << " missing in: " << text;
  EXPECT_TRUE(fs::exists(out / "blowup" / "state.bin"));
  EXPECT_TRUE(fs::exists(out / "blowup" / "vtk"));
  EXPECT_FALSE(fs::exists(out / "results.json")) << "a stopped run writes no results";
}

// The same for the air: a bound below the belt speed (the belt drags the air at 1.1 m/s) stops the run, and
// the message names the cell (index, i j k and centre) where the air is fastest.
TEST(IntegrationBlowUpDetection, AirBoundNamesTheCell) {
  const fs::path out = scratch("blowup_air");
  const std::string log = out.string() + ".log";
  const std::string cmd = kProgram + " -q run " + kSource +
                          "/scenarios/demo.yaml --duration 0.2 --set safety.max_air_speed=0.5 --out " +
                          out.string() + " > " + log + " 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  const std::string text = read(log);
  for (const char* what : {"at t = ", "air cell ", "i, j, k = ", "centre (", "safety.max_air_speed", "Likely cause",
                           "State dump"})
    EXPECT_NE(text.find(what), std::string::npos) << what << " missing in: " << text;
  EXPECT_TRUE(fs::exists(out / "blowup" / "state.bin"));
  EXPECT_FALSE(fs::exists(out / "results.json"));
}

}  // namespace

namespace {

// A checkpoint of format 2 (before the wall times were kept in it) is refused by name, not misread.
TEST(IntegrationResume, CheckpointOfAnOlderFormatIsRefusedWithItsVersion) {
  // 2: before the wall times were kept; 3: before the air's pressure history; 4: before the
  // algorithm loop's held commands; 5: before the jet source of the exit's width.
  for (const int format : {2, 3, 4, 5}) {
    const fs::path dir = scratch("old_format_" + std::to_string(format));
    fs::create_directories(dir / "checkpoint");
    fs::copy_file(kSource + "/scenarios/s1.yaml", dir / "scenario.resolved.yaml");
    {
      std::ofstream f(dir / "checkpoint" / "state.bin", std::ios::binary);
      const std::uint64_t magic = 0x534F525453494D30ull + format;  // "SORTSIM2", "SORTSIM3"
      f.write(reinterpret_cast<const char*>(&magic), sizeof magic);
      f << std::string(64, '\0');
    }
    const std::string log = dir.string() + ".log";
    const std::string cmd = kProgram + " -q run --resume " + dir.string() + " > " + log + " 2>&1";
    EXPECT_NE(std::system(cmd.c_str()), 0) << read(log);
    EXPECT_NE(read(log).find("format " + std::to_string(format)), std::string::npos) << read(log);
    EXPECT_FALSE(fs::exists(dir / "results.json"));
  }
}

}  // namespace

namespace {

// algorithm.latency: every command reaches the controller exactly that long after the frame it was
// made from (frames every 5 ms, so its issue time minus the latency lies on the frame grid), and
// the run reports the latency it ran with.
TEST(IntegrationLatency, CommandsReachTheValvesTheLatencyAfterTheirFrame) {
  const fs::path out = scratch("latency");
  const std::string log = out.string() + ".log";
  const std::string cmd = "OMP_NUM_THREADS=2 " + kProgram + " -q" + kArgs +
                          " --set algorithm.latency=0.0125 --set output.checkpoint_interval=0 --out " +
                          out.string() + " > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read(log);
  const auto r = nlohmann::json::parse(read((out / "results.json").string()));
  EXPECT_EQ(r["algorithm_statistics"]["latency_ms"].get<double>(), 12.5);
  std::istringstream csv(read((out / "activations.csv").string()));
  std::string line;
  std::getline(csv, line);
  int commands = 0;
  while (std::getline(csv, line)) {
    const double issued = std::stod(line.substr(0, line.find(',')));
    const double frames = (issued - 0.0125) / 0.005;
    EXPECT_NEAR(frames, std::round(frames), 1e-6) << line;
    ++commands;
  }
  EXPECT_GT(commands, 10);
}

}  // namespace
