// Broken scenarios, each with the error it must give. A file's first line says what the message
// must contain: "# expect: part | part | ...". The run must fail before it writes anything.
#include "sortsim/core/config.hpp"
#include "sortsim/sorter/run.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;

namespace {

std::vector<std::string> expectations(const fs::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  const std::string tag = "# expect: ";
  std::vector<std::string> parts;
  if (line.rfind(tag, 0) != 0) return parts;
  std::string rest = line.substr(tag.size());
  std::size_t pos;
  while ((pos = rest.find(" | ")) != std::string::npos) {
    parts.push_back(rest.substr(0, pos));
    rest = rest.substr(pos + 3);
  }
  parts.push_back(rest);
  return parts;
}

class IntegrationBrokenScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(IntegrationBrokenScenario, GivesItsErrorAndWritesNothing) {
  const fs::path file = fs::path(SORTSIM_SOURCE_DIR) / "tests/integration/broken" / GetParam();
  const auto expected = expectations(file);
#ifndef SORTSIM_HAVE_GRIDSORT
  if (GetParam().rfind("gridsort_", 0) == 0) GTEST_SKIP() << "built without gridsort";
#endif
  ASSERT_FALSE(expected.empty()) << file << " has no '# expect:' first line";
  const fs::path out = fs::temp_directory_path() / ("sortsim_broken_" + GetParam());
  fs::remove_all(out);
  sortsim::sorter::RunOptions o;
  o.scenario_path = file.string();
  o.out_dir = out.string();
  // Short: a file that stops being broken (a scenario default it relied on changed) fails in
  // seconds with "ran without an error" instead of running the whole scenario. Not where the
  // duration itself is what is broken.
  if (GetParam().find("duration") == std::string::npos) o.duration = 0.002;
  std::string message;
  try {
    sortsim::sorter::run_scenario(o);
  } catch (const std::exception& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << file << " ran without an error";
  for (const auto& part : expected)
    EXPECT_NE(message.find(part), std::string::npos) << "missing '" << part << "' in: " << message;
  EXPECT_FALSE(fs::exists(out)) << "a failed run left " << out;
}

std::vector<std::string> broken_files() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(fs::path(SORTSIM_SOURCE_DIR) / "tests/integration/broken"))
    if (e.path().extension() == ".yaml") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Files, IntegrationBrokenScenario, ::testing::ValuesIn(broken_files()),
                         [](const auto& info) {
                           std::string n = info.param.substr(0, info.param.size() - 5);
                           return n;
                         });

}  // namespace
