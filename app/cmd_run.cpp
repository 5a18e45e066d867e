// sortsim run [SCENARIO] ...: one sorting run into an output folder.
#include "checks.hpp"
#include "command.hpp"

#include "sortsim/core/progress.hpp"
#include "sortsim/sorter/algorithm.hpp"
#include "sortsim/sorter/run.hpp"

#include <cstdio>

namespace sortsim::app {
namespace {

void setup(CLI::App& sub) {
  static sorter::RunOptions o;
  static double duration = -1.0;
  static long long seed = -1;
  sub.add_option("scenario", o.scenario_path, "Scenario file (default: scenarios/demo.yaml)");
  sub.add_option("--duration", duration, "Simulated seconds of feeding (overrides duration)")
      ->check(check::positive());
  sub.add_option("--seed", seed, "Random seed of the particle stream and noise (overrides seed)")
      ->check(check::non_negative());
  sub.add_option("--out", o.out_dir, "Output folder (default: runs/<scenario name>-<date-time>)");
  sub.add_option("--set", o.overrides,
                 "Override a scenario value: --set dem.time_step=5e-6 (repeatable; YAML values)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sub.add_option("--algorithm", o.algorithm,
                 "Sorting algorithm (overrides algorithm.name): " + check::joined(sorter::AlgorithmRegistry::names()) +
                     "; a - reads as _");
  sub.add_flag("--force", o.force, "Write into an existing, non-empty output folder");
  sub.add_flag("--camera-frames", o.camera_frames,
               "Write the camera's PNG frames (RGB and labels) to OUT/camera/");
  sub.add_flag("--camera-video", o.camera_video, "Write a video of the camera to OUT/camera/");
  sub.add_flag("--scene-video", o.scene_video,
               "Write a side-view video of the belt end, flight and jets to OUT/scene.*");
  sub.add_option("--resume", o.resume_dir,
                 "Continue the run in this output folder from its last checkpoint");
  sub.callback([] {
    run_guarded("run", [] {
      if (duration > 0) o.duration = duration;
      if (seed >= 0) o.seed = static_cast<std::uint64_t>(seed);
      stop_on_sigterm();
      const sorter::RunSummary s = sorter::run_scenario(o);
      if (s.interrupted) {
        std::fprintf(stderr,
                     "sortsim run: stopped at t = %.6g s on request; checkpoint in %s/checkpoint: "
                     "continue with sortsim run --resume %s\n",
                     s.stopped_at, s.out_dir.c_str(), s.out_dir.c_str());
        std::exit(kExitStopped);
      }
      std::printf("%s\n", s.results_json.c_str());
      info("results in " + s.out_dir);
    });
  });
}

const bool registered = register_command(
    {"run",
     "Run a scenario: feed, transport, film, sort (algorithm in the loop), count in the hoppers; "
     "writes results.json, particles.csv, VTK series and the resolved scenario to --out",
     setup, 10});

}  // namespace
}  // namespace sortsim::app
