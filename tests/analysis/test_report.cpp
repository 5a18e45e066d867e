// The comparison read from run folders: counts, pairing, comparison.json, report.html, sweeps.
#include "fixture.hpp"
#include "sortsim/core/io.hpp"
#include "sortsim/analysis/report.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

using namespace sortsim::analysis;
using namespace sortsim::analysis::report;
using sortsim::test::FixtureAlgorithm;
using sortsim::test::FixtureParticle;
using sortsim::test::fresh_temp_dir;
using sortsim::test::write_fixture_run;
namespace fs = std::filesystem;

namespace {
const FixtureAlgorithm kNone{"none", 0.0, 0.0};
const FixtureAlgorithm kTracking{"predictive-tracking", 0.95, 0.04};
const FixtureAlgorithm kLineScan{"line-scan", 0.80, 0.08};

bool correct(const FixtureParticle& p) {
  return p.eject ? p.fate == "reject_hopper" : p.fate == "accept_hopper";
}
bool evaluated(const FixtureParticle& p) { return p.fate == "accept_hopper" || p.fate == "reject_hopper"; }
}  // namespace

TEST(AnalysisCsvTable, QuotesLineEndingsAndErrorsWithLines) {
  const auto t = CsvTable::parse("id,name,x\r\n1,\"a, b\",2.5\r\n2,\"say \"\"hi\"\"\",-1e-3\n\n", "t.csv");
  ASSERT_EQ(t.rows().size(), 2u);
  EXPECT_EQ(t.rows()[0][1], "a, b");
  EXPECT_EQ(t.rows()[1][1], "say \"hi\"");
  EXPECT_DOUBLE_EQ(t.number(1, t.column({"x"})), -1e-3);
  EXPECT_EQ(t.column({"nope", "name"}), 1);
  EXPECT_EQ(t.column({"nope"}), -1);
  try {
    CsvTable::parse("a,b\n1,2\n3\n", "bad.csv");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
  const auto u = CsvTable::parse("a,b\n1,x\n", "u.csv");
  try {
    u.number(0, 1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("u.csv:2: column 'b'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(CsvTable::parse("", "empty.csv"), std::runtime_error);
  EXPECT_THROW(CsvTable::parse("a\n\"open\n", "q.csv"), std::runtime_error);
}

TEST(AnalysisLoadRun, CountsFromResultsAndParticlesAgree) {
  const std::string root = fresh_temp_dir("report-load");
  const auto ps = write_fixture_run(root, "demo", kTracking, 1);
  const RunData d = load_run({"demo", kTracking.name, 1, root + "/demo/predictive-tracking/seed1"});
  Counts expect;
  for (const auto& p : ps) {
    if (!evaluated(p)) {
      ++expect.lost;  // lost or in flight
      continue;
    }
    if (p.eject) ++(p.fate == "reject_hopper" ? expect.tn : expect.fp);
    else ++(p.fate == "accept_hopper" ? expect.tp : expect.fn);
  }
  EXPECT_EQ(d.counts, expect);
  EXPECT_EQ(d.particle_counts, expect);
  EXPECT_TRUE(d.notes.empty());
  EXPECT_EQ(d.particles.size(), ps.size());
  EXPECT_GT(d.activations_executed, 0);
  fs::remove_all(root);
}

TEST(AnalysisLoadRun, BadInputNamesTheFile) {
  const std::string root = fresh_temp_dir("report-bad");
  write_fixture_run(root, "demo", kTracking, 1);
  const std::string dir = root + "/demo/predictive-tracking/seed1";
  sortsim::io::write_file_atomic(dir + "/results.json", "{\"counts\": ");
  try {
    load_run({"demo", "predictive-tracking", 1, dir});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("results.json"), std::string::npos) << e.what();
  }
  sortsim::io::write_file_atomic(dir + "/results.json", "{\"counts\": {\"tp\": 1}}");
  sortsim::io::write_file_atomic(dir + "/particles.csv", "id,eject\n1,1\n");
  try {
    load_run({"demo", "predictive-tracking", 1, dir});
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("particles.csv:1: expected columns id, eject and fate"),
              std::string::npos)
        << e.what();
  }
  sortsim::io::write_file_atomic(dir + "/particles.csv", "id,eject,fate\n1,maybe,accept\n");
  EXPECT_THROW(load_run({"demo", "predictive-tracking", 1, dir}), std::runtime_error);
  EXPECT_THROW(load_run({"demo", "x", 1, root + "/nothing"}), std::runtime_error);
  fs::remove_all(root);
}

TEST(AnalysisComparison, PoolsSeedsAndPairsTheSameParticles) {
  const std::string root = fresh_temp_dir("report-cmp");
  std::map<std::pair<std::string, int>, std::vector<FixtureParticle>> truth;
  std::vector<RunRef> runs;
  for (int seed : {1, 2})
    for (const auto& a : {kNone, kTracking, kLineScan}) {
      truth[{a.name, seed}] = write_fixture_run(root, "s1", a, static_cast<std::uint64_t>(seed));
      runs.push_back({"s1", a.name, static_cast<std::uint64_t>(seed),
                      root + "/s1/" + a.name + "/seed" + std::to_string(seed)});
    }
  const Comparison c = build_comparison(runs);
  ASSERT_EQ(c.scenarios.size(), 1u);
  const auto& sc = c.scenarios[0];
  EXPECT_EQ(sc.seeds, (std::vector<std::uint64_t>{1, 2}));
  ASSERT_EQ(sc.algorithms.size(), 3u);
  EXPECT_EQ(sc.algorithms[0].algorithm, "none");
  // 'none' never fires: TNR 0 and TPR 1.
  EXPECT_DOUBLE_EQ(sc.algorithms[0].tnr.rate, 0.0);
  EXPECT_DOUBLE_EQ(sc.algorithms[0].tpr.rate, 1.0);
  EXPECT_GT(sc.algorithms[1].tnr.rate, 0.85);
  ASSERT_TRUE(sc.algorithms[1].paper_tnr.has_value());
  EXPECT_DOUBLE_EQ(*sc.algorithms[1].paper_tnr, 0.982);
  EXPECT_FALSE(sc.algorithms[2].paper_tnr.has_value());
  EXPECT_TRUE(sc.notes.empty()) << sc.notes.front();

  // Paired table of tracking vs line-scan on reject-class particles, recomputed from the truth.
  PairedTable expect;
  long long unmatched = 0;
  for (int seed : {1, 2}) {
    const auto& a = truth[{kTracking.name, seed}];
    const auto& b = truth[{kLineScan.name, seed}];
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].id, b[i].id);
      if (!a[i].eject) continue;
      if (evaluated(a[i]) && evaluated(b[i]))
        expect.add(correct(a[i]), correct(b[i]));
      else if (evaluated(a[i]) != evaluated(b[i]))
        ++unmatched;
    }
  }
  const PairedResult* found = nullptr;
  for (const auto& p : sc.paired)
    if (p.a == kTracking.name && p.b == kLineScan.name && p.metric == "tnr") found = &p;
  ASSERT_NE(found, nullptr);
  EXPECT_EQ(found->stats.table.both_correct, expect.both_correct);
  EXPECT_EQ(found->stats.table.only_a_correct, expect.only_a_correct);
  EXPECT_EQ(found->stats.table.only_b_correct, expect.only_b_correct);
  EXPECT_EQ(found->stats.table.both_wrong, expect.both_wrong);
  EXPECT_EQ(found->unmatched, unmatched);
  EXPECT_GT(found->stats.difference, 0.0);  // 0.95 vs 0.80 hit rate
  EXPECT_LT(found->stats.mcnemar_p, 0.05);
  EXPECT_EQ(sc.paired.size(), 9u);  // 3 pairs x (tnr, tpr, accuracy)

  const auto j = nlohmann::json::parse(comparison_json(c));
  EXPECT_EQ(j["scenarios"][0]["algorithms"][1]["algorithm"], "predictive-tracking");
  EXPECT_EQ(j["scenarios"][0]["algorithms"][1]["paper"]["tnr"], 0.982);
  EXPECT_EQ(j["scenarios"][0]["algorithms"][0]["runs"].size(), 2u);
  EXPECT_EQ(j["scenarios"][0]["paired"].size(), 9u);
  EXPECT_TRUE(j["scenarios"][0]["paired"][0].contains("mcnemar_exact_p"));
  fs::remove_all(root);
}

// Where the runs' dynamics drift apart, the classes interleave differently in the feed and the ids
// shift; the k-th particle of a class is still the same particle (each class has its own random
// stream), and the pairing must follow it, not the id.
TEST(AnalysisComparison, PairsTheKthParticleOfEachClassWhereIdsShift) {
  const std::string root = fresh_temp_dir("report-interleave");
  const auto a = write_fixture_run(root, "demo", kTracking, 1);
  write_fixture_run(root, "demo", kLineScan, 1);
  const auto tables = [&] {
    const Comparison c = build_comparison(discover_runs(root));
    std::vector<PairedResult> p = c.scenarios.at(0).paired;
    return std::make_pair(p, c.scenarios.at(0).notes);
  };
  const auto [before, notes_before] = tables();
  ASSERT_TRUE(notes_before.empty());
  // Give line-scan's particles of the first few class changes each other's ids: every class keeps
  // its order, but id by id the classes now differ.
  const fs::path csv = fs::path(root) / "demo" / kLineScan.name / "seed1" / "particles.csv";
  std::ifstream in(csv);
  std::string header, line;
  std::getline(in, header);
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  in.close();
  ASSERT_EQ(rows.size(), a.size());
  const auto id_of = [](const std::string& r) { return r.substr(0, r.find(',')); };
  int swaps = 0;
  for (size_t i = 0; i + 1 < a.size() && swaps < 5; ++i) {
    if (a[i].eject == a[i + 1].eject) continue;
    const std::string id0 = id_of(rows[i]), id1 = id_of(rows[i + 1]);
    rows[i] = id1 + rows[i].substr(id0.size());
    rows[i + 1] = id0 + rows[i + 1].substr(id1.size());
    ++swaps;
    ++i;
  }
  ASSERT_EQ(swaps, 5);
  std::ofstream out(csv, std::ios::trunc);
  out << header << "\n";
  for (const auto& r : rows) out << r << "\n";
  out.close();
  const auto [after, notes_after] = tables();
  EXPECT_TRUE(notes_after.empty()) << notes_after.front();
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < after.size(); ++k) {
    EXPECT_EQ(after[k].stats.table.both_correct, before[k].stats.table.both_correct) << after[k].metric;
    EXPECT_EQ(after[k].stats.table.only_a_correct, before[k].stats.table.only_a_correct) << after[k].metric;
    EXPECT_EQ(after[k].stats.table.only_b_correct, before[k].stats.table.only_b_correct) << after[k].metric;
    EXPECT_EQ(after[k].stats.table.both_wrong, before[k].stats.table.both_wrong) << after[k].metric;
    EXPECT_EQ(after[k].unmatched, before[k].unmatched) << after[k].metric;
  }
  fs::remove_all(root);
}

TEST(AnalysisComparison, NotesStreamsThatAreNotIdentical) {
  const std::string root = fresh_temp_dir("report-mismatch");
  write_fixture_run(root, "demo", kNone, 1);
  sortsim::test::FixtureOptions fewer;
  fewer.particles = 300;
  write_fixture_run(root, "demo", kTracking, 1, fewer);
  const Comparison c = build_comparison(discover_runs(root));
  ASSERT_EQ(c.scenarios.size(), 1u);
  bool noted = false;
  for (const auto& n : c.scenarios[0].notes) noted |= n.find("not identical") != std::string::npos;
  EXPECT_TRUE(noted);
  fs::remove_all(root);
}

TEST(AnalysisComparison, DiscoversRunFoldersAndRefusesEmpty) {
  const std::string root = fresh_temp_dir("report-discover");
  write_fixture_run(root, "s2", kTracking, 3);
  write_fixture_run(root, "demo", kNone, 1);
  fs::create_directories(root + "/demo/none/seedx");
  fs::create_directories(root + "/demo/none/seed9");  // no results.json: not a run
  const auto runs = discover_runs(root);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].scenario, "demo");
  EXPECT_EQ(runs[1].seed, 3u);
  EXPECT_THROW(build_comparison({}), std::invalid_argument);
  EXPECT_THROW(discover_runs(root + "/missing"), std::invalid_argument);
  fs::remove_all(root);
}

TEST(AnalysisReportHtml, IsSelfContainedAndHasEverySection) {
  const std::string root = fresh_temp_dir("report-html");
  sortsim::test::FixtureOptions with_forecasts;
  with_forecasts.forecasts = true;
  write_fixture_run(root, "s1", kTracking, 1);
  write_fixture_run(root, "s1", {"gridsort", 0.93, 0.05}, 1, with_forecasts);
  write_fixture_run(root, "s2", kTracking, 1);
  write_fixture_run(root, "s2", {"gridsort", 0.9, 0.06}, 1, with_forecasts);
  write_comparison(root, discover_runs(root));
  const std::string html = sortsim::io::read_file(root + "/report.html");
  EXPECT_NE(html.find("<table id=\"table2\""), std::string::npos);
  EXPECT_NE(html.find("paper 0.982"), std::string::npos);  // predictive tracking, S1, TNR
  EXPECT_NE(html.find("paper 0.695"), std::string::npos);  // GridSort, S2, TPR
  EXPECT_NE(html.find("class=\"splitter\""), std::string::npos);
  EXPECT_NE(html.find("class=\"nozzle-line\""), std::string::npos);
  EXPECT_NE(html.find("class=\"act-executed\""), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,"), std::string::npos);
  EXPECT_NE(html.find("forecast at the nozzle array beside the truth"), std::string::npos);
  EXPECT_NE(html.find("truth: truth_200.png"), std::string::npos);
  EXPECT_NE(html.find("McNemar"), std::string::npos);
  EXPECT_NE(html.find("assignment_ms_mean"), std::string::npos);  // the algorithm's own figures
  // Self-contained: no script, no external resource (the SVG namespace is only a name).
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
  const auto j = nlohmann::json::parse(sortsim::io::read_file(root + "/comparison.json"));
  EXPECT_EQ(j["scenarios"].size(), 2u);
  fs::remove_all(root);
}

TEST(AnalysisReportFigures, ActivationRasterSwitchesToDensityForManyMarks) {
  std::vector<ActivationRecord> few{{3, 0.1, 0.008, "scheduled"}, {5, 0.2, 0.008, "blocked"}, {6, 0.3, 0.008, "late"}};
  const std::string a = svg_activation_raster("t", few, 36, 1.0);
  EXPECT_NE(a.find("act-blocked"), std::string::npos);
  EXPECT_NE(a.find("executed 1"), std::string::npos);
  EXPECT_NE(a.find("refused 2"), std::string::npos);
  std::vector<ActivationRecord> many;
  for (int i = 0; i < 5000; ++i) many.push_back({i % 36, i * 1e-3, 0.008, "executed"});
  const std::string b = svg_activation_raster("t", many, 36, 5.0);
  EXPECT_NE(b.find("density"), std::string::npos);
  EXPECT_LT(b.size(), 600000u);
}

TEST(AnalysisReportFigures, SideViewUsesTheRunsMachine) {
  const std::string root = fresh_temp_dir("report-side");
  write_fixture_run(root, "demo", kTracking, 1);
  const std::string dir = root + "/demo/predictive-tracking/seed1";
  sortsim::io::write_file_atomic(dir + "/scenario.resolved.yaml",
                                 "sorter:\n  splitter:\n    x: 0.2\n  nozzle_array:\n    x: 0.02\n");
  const auto g = side_view_geometry(dir);
  EXPECT_DOUBLE_EQ(g.splitter_x, 0.2);
  EXPECT_DOUBLE_EQ(g.nozzle_x, 0.02);
  const RunData d = load_run({"demo", "predictive-tracking", 1, dir});
  const auto tr = read_trajectories(dir + "/trajectories.csv", d.particles, 10);
  ASSERT_EQ(tr.size(), 10u);
  EXPECT_GT(tr[0].xz.size(), 5u);
  EXPECT_NE(svg_side_view("side", tr, g).find("splitter x = 0.2 m"), std::string::npos);
  fs::remove_all(root);
}

TEST(AnalysisSweep, ParsesAxesWithListsRangesAndYamlSequences) {
  auto a = parse_sweep_axis("feeder.mass_flow=0.1,0.3,0.5");
  EXPECT_EQ(a.key, "feeder.mass_flow");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.1", "0.3", "0.5"}));
  a = parse_sweep_axis("feeder.mass_flow=0.1:0.5:0.1");
  EXPECT_EQ(a.values, (std::vector<std::string>{"0.1", "0.2", "0.3", "0.4", "0.5"}));
  a = parse_sweep_axis("sorter.nozzle_array.direction=[0.5,0,0.87],[0,0,1]");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[0.5,0,0.87]", "[0,0,1]"}));
  EXPECT_THROW(parse_sweep_axis("novalues"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("=1,2"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("a=1,,2"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("a=[1,2"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("a b=1"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("a=0.5:0.1:0.1"), std::invalid_argument);
  EXPECT_THROW(parse_sweep_axis("a=0:1:x"), std::invalid_argument);
}

TEST(AnalysisSweep, PlanRoundTripsAndGathersFinishedCases) {
  const std::string root = fresh_temp_dir("report-sweep");
  const std::string scenario = root + "/demo.yaml";
  sortsim::io::write_file_atomic(scenario, "seed: 1\n");
  const auto plan = make_sweep_plan(scenario, {parse_sweep_axis("feeder.mass_flow=0.1,0.5"),
                                               parse_sweep_axis("sorter.belt.speed=1.1,1.3")},
                                    {"duration=2"}, {"none", "predictive-tracking"}, {1, 2}, 2.0);
  ASSERT_EQ(plan.cases.size(), 2u * 2 * 2 * 2);
  EXPECT_EQ(plan.cases[0].overrides,
            (std::vector<std::string>{"duration=2", "feeder.mass_flow=0.1", "sorter.belt.speed=1.1"}));
  EXPECT_EQ(plan.cases.back().point, (std::vector<std::string>{"0.5", "1.3"}));
  const auto back = sweep_plan_from_json(sweep_plan_json(plan), "plan.json");
  EXPECT_EQ(sweep_plan_json(back), sweep_plan_json(plan));
  EXPECT_THROW(sweep_plan_from_json("{}", "x.json"), std::runtime_error);
  EXPECT_THROW(make_sweep_plan(scenario, {parse_sweep_axis("a=1"), parse_sweep_axis("a=2")}, {}, {"none"},
                               {1}, std::nullopt),
               std::invalid_argument);

  // Finish every case but one with fixture runs at the case folders.
  for (const auto& c : plan.cases) {
    if (c.index == 3) continue;
    // c.dir is runs/<point>/<algorithm>/seed<k>: the fixture's <scenario> is runs/<point>.
    const std::string point_dir = fs::path(c.dir).parent_path().parent_path().string();
    const double hit = c.algorithm == "none" ? 0.0 : (c.point[0] == "0.1" ? 0.97 : 0.85);
    write_fixture_run(root, point_dir, {c.algorithm, hit, 0.03}, c.seed);
  }
  const SweepResult r = gather_sweep(root, plan);
  ASSERT_EQ(r.rows.size(), 8u);
  ASSERT_EQ(r.failed_cases.size(), 1u);
  EXPECT_NE(r.failed_cases[0].find("no results.json"), std::string::npos);
  int done = 0, failed = 0;
  for (const auto& row : r.rows) done += row.seeds_done, failed += row.seeds_failed;
  EXPECT_EQ(done, 15);
  EXPECT_EQ(failed, 1);
  EXPECT_GT(r.rows[1].tnr.rate, r.rows[5].tnr.rate);  // tracking: 0.97 vs 0.85 hit rate
  write_sweep_outputs(root, r);
  const auto csv = CsvTable::read(root + "/sweep.csv");
  EXPECT_EQ(csv.rows().size(), 8u);
  EXPECT_GE(csv.column({"feeder.mass_flow"}), 0);
  EXPECT_GE(csv.column({"tnr_lo"}), 0);
  const std::string html = sortsim::io::read_file(root + "/sweep.html");
  EXPECT_NE(html.find("TNR against feeder.mass_flow"), std::string::npos);
  EXPECT_NE(html.find("id=\"sweep-table\""), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  fs::remove_all(root);
}

// The KIT sorter's fit at 70/30 (the values its authors' code gives, public KIT-ISAS
// ControlledRecirculation, Kennlinie/zetaSeparation.m): TPR 0.972 / 0.939 / 0.852 and TNR 0.969 /
// 0.941 / 0.872 at 100 / 200 / 410 g/s.
TEST(AnalysisCharacteristic, KitFitGivesItsPublishedValues) {
  const double m[] = {100, 200, 410}, tpr[] = {0.972, 0.939, 0.852}, tnr[] = {0.969, 0.941, 0.872};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(kit_characteristic_tpr(0.7 * m[i], 0.3 * m[i]), tpr[i], 6e-4) << m[i];
    EXPECT_NEAR(kit_characteristic_tnr(0.7 * m[i], 0.3 * m[i]), tnr[i], 6e-4) << m[i];
  }
  EXPECT_EQ(kit_characteristic_tpr(0.0, 5000.0), 1.0) << "clipped to [0, 1] (a quadratic far outside its range)";
}

// A sweep over mass flow x reject fraction: the steady counts of results.json are what is pooled
// (and said so), and the characteristic figure has a banded line per algorithm and fraction and the
// KIT fit per fraction.
TEST(AnalysisCharacteristic, SweepCountsTheSteadyPartAndDrawsTheCurves) {
  const std::string root = fresh_temp_dir("report-characteristic");
  const std::string scenario = root + "/s.yaml";
  sortsim::io::write_file_atomic(scenario, "seed: 1\n");
  const auto plan = make_sweep_plan(scenario, {parse_sweep_axis("feeder.mass_flow=0.05,0.2,0.5"),
                                               parse_sweep_axis("feeder.reject_fraction=0.1,0.3")},
                                    {}, {"ideal", "predictive_tracking"}, {1}, 1.0);
  ASSERT_TRUE(is_characteristic_sweep(plan));
  for (const auto& c : plan.cases) {
    const std::string point_dir = fs::path(c.dir).parent_path().parent_path().string();
    write_fixture_run(root, point_dir, {c.algorithm, 0.95, 0.03}, c.seed);
  }
  // Case 0: a steady part with its own counts (10 + 0 accept, 3 + 1 reject).
  const fs::path res = fs::path(root) / plan.cases[0].dir / "results.json";
  auto j = nlohmann::json::parse(sortsim::io::read_file(res.string()));
  j["steady"] = {{"window_s", {0.3, 0.8}},
                 {"particles", 14},
                 {"counts", {{"tp", 10}, {"fn", 0}, {"tn", 3}, {"fp", 1}, {"lost", 0}}}};
  sortsim::io::write_file_atomic(res.string(), j.dump());
  const SweepResult r = gather_sweep(root, plan);
  ASSERT_EQ(r.steady_windows, (std::vector<std::string>{"[0.3, 0.8] s"}));
  EXPECT_TRUE(r.mixed_counting);
  EXPECT_EQ(r.rows[0].counts.tp, 10);
  EXPECT_EQ(r.rows[0].counts.tn, 3);
  EXPECT_NEAR(r.rows[0].tnr.rate, 0.75, 1e-12);
  const auto plots = characteristic_plots(r);
  ASSERT_EQ(plots.size(), 2u);
  // 2 algorithms x 2 fractions measured, 2 KIT curves.
  ASSERT_EQ(plots[0].series.size(), 6u);
  EXPECT_TRUE(plots[0].series[0].band);
  EXPECT_EQ(plots[0].series[0].x, (std::vector<double>{50, 200, 500}));
  EXPECT_NE(plots[0].series[0].dash, plots[0].series[2].dash) << "the fractions are told apart";
  EXPECT_EQ(plots[0].series[4].name, "KIT fit, reject 0.1");
  EXPECT_FALSE(plots[0].series[4].markers);
  EXPECT_LE(plots[0].series[4].x.back(), 410.0) << "the fit is drawn over its own range only";
  write_sweep_outputs(root, r);
  const std::string svg = sortsim::io::read_file(root + "/characteristic-curves.svg");
  EXPECT_NE(svg.find("KIT fit, reject 0.3"), std::string::npos);
  EXPECT_NE(svg.find("class=\"band\""), std::string::npos);
  const std::string html = sortsim::io::read_file(root + "/sweep.html");
  EXPECT_NE(html.find("Characteristic curves"), std::string::npos);
  EXPECT_NE(html.find("steady window [0.3, 0.8] s"), std::string::npos);
  fs::remove_all(root);
}

// A setting swept alone gives its TNR/TPR trade-off: a line per algorithm through the setting's
// values, each point labelled; the figure is written beside the table.
TEST(AnalysisCharacteristic, SettingSweepDrawsItsTradeOff) {
  const std::string root = fresh_temp_dir("report-trade-off");
  const std::string scenario = root + "/s.yaml";
  sortsim::io::write_file_atomic(scenario, "seed: 1\n");
  const auto plan = make_sweep_plan(scenario, {parse_sweep_axis("sorter.splitter.tip_z=-0.02,-0.015,-0.01")}, {},
                                    {"oracle", "predictive_tracking"}, {1, 2}, 1.0);
  ASSERT_TRUE(is_trade_off_sweep(plan));
  ASSERT_FALSE(is_characteristic_sweep(plan));
  for (const auto& c : plan.cases) {
    const std::string point_dir = fs::path(c.dir).parent_path().parent_path().string();
    write_fixture_run(root, point_dir, {c.algorithm, 0.95, 0.03}, c.seed);
  }
  const SweepResult r = gather_sweep(root, plan);
  const LinePlot p = trade_off_plot(r);
  ASSERT_EQ(p.series.size(), 2u);
  EXPECT_EQ(p.series[0].point_labels, (std::vector<std::string>{"-0.02", "-0.015", "-0.01"}));
  EXPECT_EQ(p.series[0].x.size(), 3u);
  EXPECT_EQ(p.series[0].x[0], r.rows[0].tpr.rate) << "x is the TPR, y the TNR";
  EXPECT_EQ(p.series[0].y[0], r.rows[0].tnr.rate);
  write_sweep_outputs(root, r);
  EXPECT_NE(sortsim::io::read_file(root + "/trade-off.svg").find("-0.015"), std::string::npos);
  EXPECT_NE(sortsim::io::read_file(root + "/sweep.html").find("Trade-off"), std::string::npos);
  EXPECT_FALSE(is_trade_off_sweep(make_sweep_plan(scenario, {parse_sweep_axis("algorithm.x.rule=kit,extent")}, {},
                                                  {"oracle"}, {1}, 1.0)))
      << "a setting that is not a number has no trade-off line";
  fs::remove_all(root);
}
