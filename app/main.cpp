// sortsim: a simulator of an optical belt sorter with the sorting algorithm in the loop.
#include "command.hpp"

#include "sortsim/core/config.hpp"
#include "sortsim/core/memory.hpp"
#include "sortsim/core/progress.hpp"
#include "sortsim/sorter/run.hpp"

#include <csignal>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace sortsim::app {

namespace {
std::vector<Command>& table() {
  static std::vector<Command> t;
  return t;
}
}  // namespace

bool register_command(Command c) {
  table().push_back(std::move(c));
  return true;
}

const std::vector<Command>& commands() {
  std::stable_sort(table().begin(), table().end(),
                   [](const Command& a, const Command& b) { return a.order < b.order; });
  return table();
}

namespace {
extern "C" void on_stop_signal(int) { sorter::request_stop(); }
}  // namespace

void stop_on_sigterm() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

void run_guarded(const std::string& name, const std::function<void()>& body) {
  try {
    body();
  } catch (const config::Error& e) {
    std::fprintf(stderr, "sortsim %s: error: %s\n", name.c_str(), e.what());
    std::exit(2);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "sortsim %s: error: %s\n", name.c_str(), e.what());
    std::exit(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sortsim %s: error: %s\n", name.c_str(), e.what());
    std::exit(1);
  }
}

}  // namespace sortsim::app

int main(int argc, char** argv) {
  using namespace sortsim::app;
  sortsim::keep_freed_memory();
  CLI::App app{
      "sortsim: a simulator of an optical belt sorter (DEM particles, air jets, area-scan camera) "
      "with the sorting algorithm in the loop.\nUse 'sortsim COMMAND --help' for a command's options."};
  app.require_subcommand(1);
  app.fallthrough();
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Print no progress, only results and errors");
  app.parse_complete_callback([&] { sortsim::set_verbose(!quiet); });
  for (const auto& c : commands()) {
    CLI::App* sub = app.add_subcommand(c.name, c.description);
    c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    // Bad options are bad input: the same words and exit status as a bad scenario.
    const auto subs = app.get_subcommands();
    const std::string who = subs.empty() ? "sortsim" : "sortsim " + subs.front()->get_name();
    std::fprintf(stderr, "%s: error: %s\nRun '%s --help' for the options.\n", who.c_str(), e.what(),
                 who.c_str());
    return 2;
  }
  return 0;
}
