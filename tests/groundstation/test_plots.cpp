// Figures and report of a run folder: a real skein-sim run of a small scenario, then
// makeRunArtifacts / skein-plot on it; every PNG is decoded with libpng.
#include <gtest/gtest.h>

#include <png.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "skein/results/plots.hpp"
#include "support/run_command.hpp"

namespace fs = std::filesystem;

namespace {

using skein::test::runCommand;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Png {
  bool ok = false;
  std::string error;
  unsigned width = 0, height = 0;
  std::size_t distinct_colours = 0;
  double non_white_fraction = 0;
};

// Decodes the whole image (libpng's simplified API), so a truncated or corrupt file fails.
Png decodePng(const fs::path& path) {
  Png out;
  png_image image;
  std::memset(&image, 0, sizeof(image));
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    out.error = image.message;
    return out;
  }
  image.format = PNG_FORMAT_RGB;
  std::vector<png_byte> pixels(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, pixels.data(), 0, nullptr)) {
    out.error = image.message;
    png_image_free(&image);
    return out;
  }
  out.ok = true;
  out.width = image.width;
  out.height = image.height;
  std::set<unsigned> colours;
  std::size_t non_white = 0;
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3) {
    const unsigned c = (pixels[i] << 16) | (pixels[i + 1] << 8) | pixels[i + 2];
    if (colours.size() < 1000) colours.insert(c);
    if (c != 0xffffff) ++non_white;
  }
  out.distinct_colours = colours.size();
  out.non_white_fraction = static_cast<double>(non_white) / (pixels.size() / 3);
  return out;
}

// 16 s, three UAVs (ids 1, 2, 4: the inputs figure's default UAV is there), an obstacle near the
// path and a sharp left turn from 6 s, so that every part of every figure has something to draw.
const char* kScenario = R"(name: plot_test_sharp_turn
duration_s: 16
dt_s: 0.5
horizon: 5
reference:
  x_m: 0
  y_m: 0
  heading_deg: 90
  speed_mps: 150
  turns:
    - {from_s: 6, to_s: 12, rate_radps: -0.05}
obstacles:
  - {x_m: 1500, y_m: 900, radius_m: 300}
delay: {max_steps: 2}
uavs:
  - {id: 1, offset_m: [0, 300], initial: {x_m: -100, y_m: 100, heading_deg: 80, speed_mps: 150, roll_deg: 0}}
  - {id: 2, offset_m: [-300, 0], initial: {x_m: -700, y_m: 500, heading_deg: 95, speed_mps: 140, roll_deg: 0}}
  - {id: 4, offset_m: [300, 0], initial: {x_m: -600, y_m: -500, heading_deg: 90, speed_mps: 155, roll_deg: 0}}
)";

fs::path freshDir(const std::string& name) {
  // ctest runs every test in its own process, in parallel: the pid keeps their folders apart.
  const fs::path dir =
      fs::temp_directory_path() / ("skein_plots_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes the scenario into `dir` and runs skein-sim into dir/run. Returns the run folder.
fs::path simulate(const fs::path& dir) {
  const fs::path scenario = dir / "scenario.yaml";
  std::ofstream(scenario) << kScenario;
  const fs::path run = dir / "run";
  const auto r = runCommand({SKEIN_SIM_BIN, "--quiet", "--scenario", scenario.string(), "--out", run.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return run;
}

}  // namespace

// ------------------------------------------------------------------ one small run, all artifacts

class PlotArtifactsTest : public ::testing::Test {
 protected:
  static fs::path root, run;
  static skein::RunArtifacts artifacts;
  static std::string error;

  static void SetUpTestSuite() {
    root = freshDir("artifacts");
    run = simulate(root);
    skein::PlotOptions opt;
    opt.quiet = true;
    try {
      artifacts = skein::makeRunArtifacts(run, opt);
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root); }
  void SetUp() override { ASSERT_TRUE(error.empty()) << error; }
};
fs::path PlotArtifactsTest::root, PlotArtifactsTest::run;
skein::RunArtifacts PlotArtifactsTest::artifacts;
std::string PlotArtifactsTest::error;

TEST_F(PlotArtifactsTest, EveryPngDecodesWithTheExpectedSize) {
  const skein::PlotOptions defaults;
  const auto names = skein::figureNames(4);
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(artifacts.figures.size(), names.size());
  for (const std::string& name : names) {
    const fs::path png = run / "plots" / (name + ".png");
    ASSERT_TRUE(fs::is_regular_file(png)) << png;
    const Png img = decodePng(png);
    ASSERT_TRUE(img.ok) << png << ": " << img.error;
    EXPECT_EQ(img.width, static_cast<unsigned>(defaults.png_width)) << png;
    EXPECT_EQ(img.height, static_cast<unsigned>(defaults.png_height)) << png;
    EXPECT_GE(img.width, 1000u);
    EXPECT_GE(img.height, 700u);
    // Not a blank canvas: lines in several colours, text and axes.
    EXPECT_GT(img.distinct_colours, 20u) << png;
    EXPECT_GT(img.non_white_fraction, 0.01) << png;
  }
}

TEST_F(PlotArtifactsTest, EverySvgExistsWithTheExpectedSize) {
  EXPECT_EQ(artifacts.svgs.size(), 5u);
  for (const std::string& name : skein::figureNames(4)) {
    const fs::path svg = run / "plots" / (name + ".svg");
    ASSERT_TRUE(fs::is_regular_file(svg)) << svg;
    const std::string text = readText(svg);
    EXPECT_NE(text.find("<svg"), std::string::npos) << svg;
    EXPECT_NE(text.find("width=\"1400\" height=\"1000\""), std::string::npos) << svg;
    EXPECT_NE(text.find("</svg>"), std::string::npos) << svg << " is truncated";
  }
}

TEST_F(PlotArtifactsTest, ReportHasTheVerdictLinesAndLinksTheFigures) {
  ASSERT_EQ(artifacts.report, run / "report.md");
  const std::string report = readText(artifacts.report);
  EXPECT_NE(report.find("# Run report: plot_test_sharp_turn"), std::string::npos);
  EXPECT_NE(report.find("scenario.yaml"), std::string::npos) << "source file";
  EXPECT_NE(report.find("| clock | lockstep |"), std::string::npos);
  EXPECT_NE(report.find("| QoS profile |"), std::string::npos);
  for (const char* claim : {"Convergence", "No collision", "Inputs within bounds",
                            "Obstacles avoided", "Roll saturates in the sharp turn",
                            "Errors grow in the sharp turn"}) {
    const bool pass = report.find("- **PASS** " + std::string(claim)) != std::string::npos;
    const bool fail = report.find("- **FAIL** " + std::string(claim)) != std::string::npos;
    EXPECT_TRUE(pass != fail) << "one verdict line for '" << claim << "'\n" << report;
  }
  // A 16 s run cannot form up by the paper's 100 s claim... but it has not been given the time:
  // the line must say by how much or that a UAV never formed.
  const auto conv = report.find("Convergence");
  ASSERT_NE(conv, std::string::npos);
  const std::string line = report.substr(conv, report.find('\n', conv) - conv);
  EXPECT_TRUE(line.find("never formed") != std::string::npos ||
              line.find("late") != std::string::npos || line.find("before") != std::string::npos)
      << line;
  for (const std::string& name : skein::figureNames(4)) {
    EXPECT_NE(report.find("](plots/" + name + ".png)"), std::string::npos) << name;
    EXPECT_NE(report.find("](plots/" + name + ".svg)"), std::string::npos) << name;
  }
  // Per-UAV table and safety figures.
  EXPECT_NE(report.find("| UAV | formed at [s]"), std::string::npos);
  for (const char* key : {"Min separation", "Min obstacle clearance", "Collisions",
                          "Obstacle incursions", "Bound violations"})
    EXPECT_NE(report.find(key), std::string::npos) << key;
}

TEST_F(PlotArtifactsTest, KeepsTheDataAndScriptsThatDrewTheFigures) {
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "data" / "uav4.dat"));
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "data" / "pair_1_2.dat"));
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "data" / "obstacles.dat"));
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "data" / "reference.dat"));
  const std::string traj = readText(run / "plots" / "gnuplot" / "trajectories.gp");
  EXPECT_NE(traj.find("set size ratio -1"), std::string::npos) << "equal axis scale";
  EXPECT_NE(traj.find("with circles"), std::string::npos) << "obstacles at true scale";
  EXPECT_EQ(artifacts.scenario_used, (root / "scenario.yaml").string());
  EXPECT_TRUE(artifacts.warnings.empty());
}

// ------------------------------------------------------------------ skein-plot on a run folder

class SkeinPlotCliTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override { dir = freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir); }
  static std::string plot() { return SKEIN_PLOT_BIN; }
};

TEST_F(SkeinPlotCliTest, EmptyFolderFailsNamingTheMissingLog) {
  const auto r = runCommand({plot(), dir.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find((dir / "log.csv").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("missing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "report.md"));
}

TEST_F(SkeinPlotCliTest, MissingFolderFails) {
  const auto r = runCommand({plot(), (dir / "nope").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
}

TEST_F(SkeinPlotCliTest, HelpListsEveryOption) {
  const auto r = runCommand({plot(), "--help"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* opt : {"DIR", "--uav", "--scenario", "--gnuplot", "--width", "--height",
                          "--marks", "--deadline", "--sharp-turn", "--quiet"})
    EXPECT_NE(r.output.find(opt), std::string::npos) << opt << "\n" << r.output;
}

TEST_F(SkeinPlotCliTest, DrawsTheChosenUavAndQuietPrintsNothing) {
  const fs::path run = simulate(dir);
  const auto r = runCommand({plot(), "--quiet", "--uav", "2", run.string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;
  const Png img = decodePng(run / "plots" / "uav2_inputs.png");
  EXPECT_TRUE(img.ok) << img.error;
  EXPECT_NE(readText(run / "report.md").find("](plots/uav2_inputs.png)"), std::string::npos);
}

// A folder given relative to the working directory (as `demo.sh --out results/demo` does): gnuplot
// runs in the plots folder, and still finds its scripts.
TEST_F(SkeinPlotCliTest, RelativeFolderIsDrawn) {
  simulate(dir);
  const auto r = runCommand({plot(), "--quiet", "run"}, dir.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const Png img = decodePng(dir / "run" / "plots" / "trajectories.png");
  EXPECT_TRUE(img.ok) << img.error;
}

TEST_F(SkeinPlotCliTest, UnknownUavFailsNamingTheUavs) {
  const fs::path run = simulate(dir);
  const auto r = runCommand({plot(), "--uav", "9", run.string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no rows of UAV 9"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1, 2, 4"), std::string::npos) << r.output;
}

// ------------------------------------------------------------------ makeRunArtifacts errors

class MakeRunArtifactsErrorTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override { dir = freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(MakeRunArtifactsErrorTest, FolderWithoutLogThrowsWithThePath) {
  try {
    skein::makeRunArtifacts(dir);
    FAIL() << "no exception";
  } catch (const skein::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "log.csv").string()), std::string::npos) << e.what();
  }
}

TEST_F(MakeRunArtifactsErrorTest, LogWithoutSummaryThrowsNamingTheSummary) {
  std::ofstream(dir / "log.csv") << "step,t_s,id\n";
  try {
    skein::makeRunArtifacts(dir);
    FAIL() << "no exception";
  } catch (const skein::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("summary.json"), std::string::npos) << e.what();
  }
}

TEST_F(MakeRunArtifactsErrorTest, LogWithMissingColumnsNamesThem) {
  std::ofstream(dir / "log.csv") << "step,t_s,id\n0,0,1\n";
  std::ofstream(dir / "summary.json") << "{\"scenario\": \"x\"}\n";
  try {
    skein::makeRunArtifacts(dir);
    FAIL() << "no exception";
  } catch (const skein::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("x_m"), std::string::npos) << e.what();
  }
}

TEST_F(MakeRunArtifactsErrorTest, MissingGnuplotStillWritesTheReport) {
  const fs::path run = simulate(dir);
  skein::PlotOptions opt;
  opt.quiet = true;
  opt.gnuplot = "skein-no-such-gnuplot";
  try {
    skein::makeRunArtifacts(run, opt);
    FAIL() << "no exception";
  } catch (const skein::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("skein-no-such-gnuplot"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_regular_file(run / "report.md"));
}

// ------------------------------------------------------------------ scenario file gone

class ScenarioFallbackTest : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override { dir = freshDir(::testing::UnitTest::GetInstance()->current_test_info()->name()); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(ScenarioFallbackTest, WithoutTheScenarioFileFiguresAndReportStillComeOut) {
  const fs::path run = simulate(dir);
  fs::remove(dir / "scenario.yaml");
  skein::PlotOptions opt;
  opt.quiet = true;
  const skein::RunArtifacts out = skein::makeRunArtifacts(run, opt);
  EXPECT_EQ(out.figures.size(), 5u);
  EXPECT_TRUE(out.scenario_used.empty());
  ASSERT_EQ(out.warnings.size(), 1u);
  EXPECT_NE(out.warnings[0].find("scenario.yaml"), std::string::npos) << out.warnings[0];
  const std::string report = readText(out.report);
  EXPECT_NE(report.find("not found"), std::string::npos);
  EXPECT_NE(report.find("## Notes"), std::string::npos);
  for (const std::string& name : skein::figureNames(4))
    EXPECT_TRUE(decodePng(run / "plots" / (name + ".png")).ok) << name;
}

TEST_F(ScenarioFallbackTest, ScenarioInMemoryIsUsedAsIs) {
  const fs::path run = simulate(dir);
  const skein::Scenario sc = skein::loadScenario((dir / "scenario.yaml").string());
  fs::remove(dir / "scenario.yaml");
  skein::PlotOptions opt;
  opt.quiet = true;
  opt.scenario = &sc;
  const skein::RunArtifacts out = skein::makeRunArtifacts(run, opt);
  EXPECT_TRUE(out.warnings.empty());
  EXPECT_TRUE(fs::is_regular_file(run / "plots" / "data" / "reference.dat"));
}
