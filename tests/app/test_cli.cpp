// The penumbra command line in-process (app::run_cli, app/cli.h): for every subcommand its flags,
// bad values, unknown flags, missing and unreadable files, the exit codes and the messages, and
// small successful runs. What README.md ("The command line") documents is asserted as written:
// bad values and bad files are refused with `penumbra: error: FILE: OBJECT_PATH: problem` and a
// non-zero exit, warnings go to standard error, `info --format json` prints one object per mesh
// and line with the listed keys. CLI11 refuses what fails at parsing (unknown flags, values that
// fail an option's check) with its own message and code. Small scenes, small frames, 1 thread.
// Also the app's atomic text writer (app::write_text, the stress report) on failures that happen
// for root too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli.h"
#include "app/cli_common.h"
#include "pipeline/image_io.h"
#include "testing/golden.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

// penumbra ARGS..., in this process, with standard output and standard error captured.
CliRun run(std::vector<std::string> args) {
  args.insert(args.begin(), "penumbra");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  CliRun r;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  r.code = app::run_cli(static_cast<int>(args.size()), argv.data());
  r.err = testing::internal::GetCapturedStderr();
  r.out = testing::internal::GetCapturedStdout();
  return r;
}

std::string describe(const CliRun& r) { return "exit " + std::to_string(r.code) + "\nstdout: " + r.out + "\nstderr: " + r.err; }

int code(CLI::ExitCodes c) { return static_cast<int>(c); }

// CLI11's refusal of a parse error: its message, then its hint, on standard error; nothing on
// standard output.
void expect_cli11(const CliRun& r, CLI::ExitCodes c, const std::string& message) {
  EXPECT_EQ(r.code, code(c)) << describe(r);
  EXPECT_EQ(r.err, message + "\nRun with --help for more information.\n") << describe(r);
  EXPECT_EQ(r.out, "") << describe(r);
}

// Penumbra's refusal: exactly one line `penumbra: error: MESSAGE` on standard error.
void expect_error(const CliRun& r, int exit_code, const std::string& message) {
  EXPECT_EQ(r.code, exit_code) << describe(r);
  EXPECT_EQ(r.err, "penumbra: error: " + message + "\n") << describe(r);
}

// A fresh folder for the running test.
fs::path test_dir() {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(testkit::output_path("cli")) / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::vector<std::string> temp_files_in(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A glTF that is valid JSON and valid glTF structure up to one fault: the mesh's primitive reads
// an accessor that does not exist.
const char* kBadAccessorGltf = R"({
  "asset": {"version": "2.0"},
  "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 7}}]}]
})";

// The option sets every scene-loading subcommand shares, and the small fast configuration.
const std::vector<std::string> kSmall = {"--scene", "sphere", "--res", "64x48", "--threads", "1"};

}  // namespace

// ---- the program ------------------------------------------------------------------------------

TEST(Cli, NoSubcommandIsRefusedByCli11) {
  expect_cli11(run({}), CLI::ExitCodes::RequiredError, "A subcommand is required");
}

// CLI11 reads an unknown word where a subcommand must be as no subcommand at all.
TEST(Cli, UnknownSubcommandIsRefusedByCli11) {
  expect_cli11(run({"frobnicate"}), CLI::ExitCodes::RequiredError, "A subcommand is required");
}

TEST(Cli, HelpExitsZeroAndListsTheSubcommands) {
  const CliRun r = run({"--help"});
  EXPECT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "");
  for (const char* s : {"render", "bench", "stress", "info"}) EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  const CliRun sub = run({"render", "--help"});
  EXPECT_EQ(sub.code, 0) << describe(sub);
  for (const char* s : {"--res", "--threads", "--out", "--algo", "--pcf", "--shadow-res"})
    EXPECT_NE(sub.out.find(s), std::string::npos) << s;
}

// ---- render -----------------------------------------------------------------------------------

TEST(CliRender, UnknownFlag) {
  expect_cli11(run({"render", "--bogus"}), CLI::ExitCodes::ExtrasError, "The following argument was not expected: --bogus");
}

TEST(CliRender, BadResolutions) {
  for (const char* res : {"0x0", "abc", "64x", "x48", "64x48x2", "16385x16", "-64x48"}) {
    SCOPED_TRACE(res);
    expect_cli11(run({"render", "--res", res}), CLI::ExitCodes::ValidationError,
                 std::string("--res: expected WxH with W and H in 1..16384"));
  }
}

TEST(CliRender, BadThreadCounts) {
  expect_cli11(run({"render", "--threads", "0"}), CLI::ExitCodes::ValidationError, "--threads: Value 0 not in range 1 to 256");
  expect_cli11(run({"render", "--threads", "257"}), CLI::ExitCodes::ValidationError, "--threads: Value 257 not in range 1 to 256");
  // The range check reads the text before the conversion would.
  expect_cli11(run({"render", "--threads", "two"}), CLI::ExitCodes::ValidationError, "--threads: Value two not in range 1 to 256");
}

TEST(CliRender, UnknownAlgorithmAndChoices) {
  CliRun r = run({"render", "--algo", "nosuch"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--algo: nosuch not in {", 0), 0u) << r.err;
  for (const char* a : {"none", "shadowmap", "pcf", "pcss", "sv-zpass", "sv-zfail", "accum", "wedges", "wedges-split"})
    EXPECT_NE(r.err.find(a), std::string::npos) << a << " missing from " << r.err;
  r = run({"render", "--simd", "avx512"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--simd: avx512 not in {", 0), 0u) << r.err;
  r = run({"render", "--floor", "maybe"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--floor: maybe not in {", 0), 0u) << r.err;
}

// Knob ranges come from the registry's descriptors (shadows/shadow_map.h, accumulation.h).
TEST(CliRender, OutOfRangeKnobs) {
  expect_cli11(run({"render", "--pcf", "0"}), CLI::ExitCodes::ValidationError, "--pcf: Value 0 not in range 1 to 64");
  expect_cli11(run({"render", "--pcf", "65"}), CLI::ExitCodes::ValidationError, "--pcf: Value 65 not in range 1 to 64");
  expect_cli11(run({"render", "--shadow-res", "255"}), CLI::ExitCodes::ValidationError,
               "--shadow-res: Value 255 not in range 256 to 8192");
  expect_cli11(run({"render", "--shadow-res", "8193"}), CLI::ExitCodes::ValidationError,
               "--shadow-res: Value 8193 not in range 256 to 8192");
  expect_cli11(run({"render", "--samples", "0"}), CLI::ExitCodes::ValidationError, "--samples: Value 0 not in range 1 to 4096");
  expect_cli11(run({"render", "--resolution", "0"}), CLI::ExitCodes::ValidationError,
               "--resolution: Value 0 not in range 1 to 100000");
  expect_cli11(run({"render", "--light-radius", "-1"}), CLI::ExitCodes::ValidationError,
               "--light-radius: expected a positive number, got '-1'");
}

// wedges-split's K: CLI11 checks the range; a K in range that is not a square is refused when
// the technique is configured (shadows/wedges_split.h), exit 1, and writes nothing.
TEST(CliRender, SplitMustBeASquare) {
  expect_cli11(run({"render", "--algo", "wedges-split", "--split", "65"}), CLI::ExitCodes::ValidationError,
               "--split: Value 65 not in range 1 to 64");
  const fs::path out = test_dir() / "x.png";
  const CliRun r = run({"render", "--algo", "wedges-split", "--split", "8", "--res", "64x48", "--out", out.string()});
  expect_error(r, 1, "--split: 8 is not a square: the light splits into an n x n grid, K = 1, 4, 9, 16, 25, 36, 49 or 64");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run({"render", "--algo", "wedges-split", "--split", "9", "--res", "64x48", "--out", out.string()}).code, 0);
  EXPECT_TRUE(fs::exists(out));
}

// --light-size is checked when the scene loads, after parsing: CLI::ValidationError, exit 2.
TEST(CliRender, BadLightSizeIsAValidationErrorWithExitTwo) {
  const CliRun r = run({"render", "--light-size", "0x1", "--out", (test_dir() / "x.png").string()});
  expect_error(r, 2, "--light-size: expected WxH with positive numbers W and H, got '0x1'");
  EXPECT_EQ(r.out, "");
}

TEST(CliRender, UnknownSceneNameListsTheChoices) {
  const CliRun r = run({"render", "--scene", "teapot"});
  expect_error(r, 1, "teapot: unknown scene: expected bunny|sphere|torus|knot|fence|boxes|slabs|shapes|PATH.gltf|PATH.glb");
}

TEST(CliRender, MissingSceneFile) {
  const std::string path = (test_dir() / "missing.gltf").string();
  const fs::path out = test_dir() / "out.png";
  const CliRun r = run({"render", "--scene", path, "--out", out.string()});
  expect_error(r, 1, path + ": cannot open: no such file");
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliRender, SceneThatIsAFolder) {
  const fs::path dir = test_dir() / "folder.gltf";
  fs::create_directories(dir);
  expect_error(run({"render", "--scene", dir.string()}), 1, dir.string() + ": cannot open: not a regular file");
}

TEST(CliRender, CorruptSceneFileNamesTheFileAndTheParser) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "broken.gltf").string();
  write_file(path, "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");   // cut off
  const fs::path out = dir / "out.png";
  const CliRun r = run({"render", "--scene", path, "--out", out.string()});
  EXPECT_EQ(r.code, 1) << describe(r);
  EXPECT_EQ(r.err.rfind("penumbra: error: " + path + ": JSON: parse error at line 1, column 42: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliRender, InvalidSceneFileNamesTheObjectPath) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "bad_accessor.gltf").string();
  write_file(path, kBadAccessorGltf);
  const CliRun r = run({"render", "--scene", path, "--out", (dir / "out.png").string()});
  expect_error(r, 1, path + ": meshes[0].primitives[0].attributes.POSITION: refers to accessors[7], but there are 0 accessors");
}

TEST(CliRender, ResolutionOnAGltfSceneIsRefused) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "bad_accessor.gltf").string();
  write_file(path, kBadAccessorGltf);
  expect_error(run({"render", "--scene", path, "--resolution", "8"}), 1,
               path + ": --resolution applies to procedural built-in scenes only");
}

TEST(CliRender, SmallRunWritesThePngItNames) {
  const fs::path dir = test_dir();
  const std::string out = (dir / "small.png").string();
  std::vector<std::string> args = {"render", "--algo", "pcf", "--shadow-res", "256", "--out", out};
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "");
  const std::regex line("penumbra render: scene sphere, pcf, 64x48, 1 threads, [0-9]+\\.[0-9]{2} ms -> (.*)\n");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(r.out, m, line)) << r.out;
  EXPECT_EQ(m[1].str(), out);
  const Image img = read_image(out);
  EXPECT_EQ(img.width, 64);
  EXPECT_EQ(img.height, 48);
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(CliRender, VisibilityStencilAndStats) {
  const fs::path dir = test_dir();
  const std::string out = (dir / "c.png").string(), vis = (dir / "v.exr").string(), st = (dir / "s.png").string();
  std::vector<std::string> args = {"render", "--algo", "sv-zfail", "--out", out, "--visibility", vis, "--stencil", st, "--stats"};
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  const nlohmann::json j = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(j.at("algo"), "sv-zfail");
  ASSERT_TRUE(j.at("total_ms").is_number());
  EXPECT_TRUE(std::isfinite(j.at("total_ms").get<double>()) && j.at("total_ms").get<double>() >= 0.0);
  for (const char* k : {"silhouette_edges", "volume_triangles", "stencil_fragments"}) EXPECT_TRUE(j.contains(k)) << k << " " << lines[0];
  for (const std::string& p : {out, vis, st}) {
    const Image img = read_image(p);
    EXPECT_EQ(img.width, 64) << p;
    EXPECT_EQ(img.height, 48) << p;
  }
  EXPECT_EQ(read_image(vis).channels, 1);
}

// Images go to a temporary name, then are renamed into place (design contract 5); a missing
// folder is created.
TEST(CliRender, OutputInAFolderThatDoesNotExistIsCreated) {
  const fs::path dir = test_dir();
  const std::string out = (dir / "new" / "deeper" / "x.png").string();
  std::vector<std::string> args = {"render", "--algo", "none", "--out", out};
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(read_image(out).width, 64);
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(CliRender, OutputUnderARegularFileFailsAndLeavesNothing) {
  const fs::path dir = test_dir();
  write_file(dir / "blocker", "a file where a folder should be");
  const std::string out = (dir / "blocker" / "x.png").string();
  std::vector<std::string> args = {"render", "--algo", "none", "--out", out};
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  const CliRun r = run(args);
  expect_error(r, 1, "cannot write PNG '" + out + "': cannot create folder '" + (dir / "blocker").string() + "': Not a directory");
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(read_file(dir / "blocker"), "a file where a folder should be");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(CliRender, OutputThatIsAFolderFailsAndKeepsIt) {
  const fs::path dir = test_dir();
  const fs::path out = dir / "taken.png";
  fs::create_directories(out);
  write_file(out / "keep.txt", "keep me");
  std::vector<std::string> args = {"render", "--algo", "none", "--out", out.string()};
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  const CliRun r = run(args);
  EXPECT_EQ(r.code, 1) << describe(r);
  EXPECT_EQ(r.err.rfind("penumbra: error: cannot write PNG '" + out.string() + "': cannot move '", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("' into place: "), std::string::npos) << r.err;
  EXPECT_EQ(read_file(out / "keep.txt"), "keep me");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

// ---- bench ------------------------------------------------------------------------------------

TEST(CliBench, UnknownFlag) {
  expect_cli11(run({"bench", "--bogus"}), CLI::ExitCodes::ExtrasError, "The following argument was not expected: --bogus");
}

TEST(CliBench, BadValues) {
  expect_cli11(run({"bench", "--res", "0x0"}), CLI::ExitCodes::ValidationError, "--res: expected WxH with W and H in 1..16384");
  expect_cli11(run({"bench", "--res", "abc"}), CLI::ExitCodes::ValidationError, "--res: expected WxH with W and H in 1..16384");
  expect_cli11(run({"bench", "--threads", "0"}), CLI::ExitCodes::ValidationError, "--threads: Value 0 not in range 1 to 256");
  expect_cli11(run({"bench", "--frames", "0"}), CLI::ExitCodes::ValidationError, "--frames: Value 0 not in range 1 to 10000");
  expect_cli11(run({"bench", "--truth-samples", "0"}), CLI::ExitCodes::ValidationError,
               "--truth-samples: Value 0 not in range 1 to 65536");
  expect_cli11(run({"bench", "--peer-rounds", "0"}), CLI::ExitCodes::ValidationError, "--peer-rounds: Value 0 not in range 1 to 100");
  expect_cli11(run({"bench", "--pcf", "99"}), CLI::ExitCodes::ValidationError, "--pcf: Value 99 not in range 1 to 64");
  CliRun r = run({"bench", "--format", "xml"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--format: xml not in {", 0), 0u) << r.err;
  r = run({"bench", "--algo", "nosuch"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--algo: nosuch not in {", 0), 0u) << r.err;
  r = run({"bench", "--blocks", "nosuch"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--blocks: nosuch not in {", 0), 0u) << r.err;
}

TEST(CliBench, RefusedCombinationsExitOne) {
  expect_error(run({"bench", "--scaling", "--threads", "1"}), 1,
               "--scaling compares 1 thread with --threads N, which must be at least 2 (got 1)");
  expect_error(run({"bench", "--scaling", "--truth"}), 1,
               "--scaling times frames only: drop --truth, --sweep, --quick, --blocks, --peer");
  expect_error(run({"bench", "--peer", "--truth"}), 1, "--peer times frames only: drop --truth, --sweep, --quick");
  expect_error(run({"bench", "--peer", "--floor", "on"}), 1,
               "--peer: the peer renders the scene as loaded by name; drop --resolution, --light-*, --floor");
}

TEST(CliBench, MissingAndCorruptSceneFiles) {
  const fs::path dir = test_dir();
  const std::string missing = (dir / "missing.glb").string();
  expect_error(run({"bench", "--algo", "none", "--scene", missing, "--res", "32x24", "--frames", "1"}), 1,
               missing + ": cannot open: no such file");
  const std::string bad = (dir / "bad_accessor.gltf").string();
  write_file(bad, kBadAccessorGltf);
  expect_error(run({"bench", "--algo", "none", "--scene", bad, "--res", "32x24", "--frames", "1"}), 1,
               bad + ": meshes[0].primitives[0].attributes.POSITION: refers to accessors[7], but there are 0 accessors");
}

TEST(CliBench, OneConfigurationPrintsJsonOrCsv) {
  const std::vector<std::string> base = {"bench", "--algo", "none", "--scene", "sphere", "--res", "32x24", "--threads", "1",
                                         "--frames", "1"};
  CliRun r = run(base);
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "");
  std::vector<std::string> lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 1u) << r.out;
  const nlohmann::json j = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(j.at("algo"), "none");
  EXPECT_EQ(j.at("scene"), "sphere");
  EXPECT_EQ(j.at("res"), "32x24");
  EXPECT_EQ(j.at("threads"), 1);
  for (const char* k : {"median_ms", "min_ms", "max_ms"}) {
    ASSERT_TRUE(j.contains(k) && j.at(k).is_number()) << k << " " << lines[0];
    EXPECT_GE(j.at(k).get<double>(), 0.0) << k;
  }
  EXPECT_FALSE(j.contains("mae")) << "no --truth, no error";

  std::vector<std::string> csv = base;
  csv.insert(csv.end(), {"--format", "csv"});
  r = run(csv);
  ASSERT_EQ(r.code, 0) << describe(r);
  lines = lines_of(r.out);
  ASSERT_EQ(lines.size(), 2u) << r.out;
  EXPECT_EQ(std::count(lines[0].begin(), lines[0].end(), ','), std::count(lines[1].begin(), lines[1].end(), ',')) << r.out;
  EXPECT_EQ(lines[0].rfind("algo,", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("none,", 0), 0u) << lines[1];
}

// ---- stress -----------------------------------------------------------------------------------

TEST(CliStress, UnknownFlagAndBadValues) {
  expect_cli11(run({"stress", "--bogus"}), CLI::ExitCodes::ExtrasError, "The following argument was not expected: --bogus");
  expect_cli11(run({"stress", "--threads", "0"}), CLI::ExitCodes::ValidationError, "--threads: Value 0 not in range 1 to 256");
  for (const char* bad : {"-1", "soon", "inf", "nan", "1s"})
    expect_cli11(run({"stress", "--time-limit", bad}), CLI::ExitCodes::ValidationError,
                 std::string("--time-limit: expected a number of seconds >= 0 (0: no limit), got '") + bad + "'");
  CliRun r = run({"stress", "--format", "xml"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--format: xml not in {", 0), 0u) << r.err;
  r = run({"stress", "--algo", "nosuch"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--algo: nosuch not in {", 0), 0u) << r.err;
}

// The quick matrix through one algorithm: 33 points, well under a second.
std::vector<std::string> quick_stress(const std::string& out, const std::string& limit) {
  return {"stress", "--quick", "--algo", "none", "--threads", "1", "--out", out, "--time-limit", limit};
}

TEST(CliStress, QuickMatrixWritesTheReportAndOneJsonObjectPerRun) {
  const fs::path dir = test_dir();
  const std::string out = (dir / "new" / "STRESS.md").string();
  std::vector<std::string> args = quick_stress(out, "0");
  args.insert(args.end(), {"--format", "json"});
  const CliRun r = run(args);
  ASSERT_EQ(r.code, 0) << describe(r);
  const std::string md = read_file(out);
  EXPECT_EQ(md.rfind("# Numerical stress (issue 9)\n", 0), 0u) << md.substr(0, 200);
  EXPECT_NE(md.find("Made by `penumbra stress --quick --algo none --threads 1 --out " + out + " --time-limit 0 --format json`"),
            std::string::npos)
      << md.substr(0, 400);
  EXPECT_TRUE(temp_files_in(dir).empty());
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 2u) << r.out;
  const nlohmann::json summary = nlohmann::json::parse(lines.back());
  EXPECT_EQ(summary.at("failures"), 0);
  const int points = summary.at("points").get<int>();
  EXPECT_GT(points, 0);
  EXPECT_EQ(summary.at("runs").get<int>(), 2 * points) << "coverage and none per point";
  EXPECT_EQ(static_cast<int>(lines.size()) - 1, 2 * points);
  EXPECT_TRUE(summary.at("seconds").is_number());
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(lines[i]);
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    EXPECT_EQ(keys, (std::vector<std::string>{"axis", "point", "algo", "ok", "ms", "zpass_valid", "failures", "notes"})) << lines[i];
    EXPECT_EQ(j.at("ok"), true) << lines[i];
  }
  for (const auto& l : lines_of(r.err)) EXPECT_EQ(l.rfind("penumbra stress: ", 0), 0u) << l;
}

// The command's time limit: a limit no render can meet fails every (point, algorithm) run, in the
// text report on standard output, and the exit code says so; the coverage checks have none.
TEST(CliStress, TimeLimitFailsEveryRunPastItAndExitsOne) {
  const fs::path dir = test_dir();
  const CliRun r = run(quick_stress((dir / "STRESS.md").string(), "1e-9"));
  EXPECT_EQ(r.code, 1) << describe(r);
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 2u) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_match(lines.back(), m, std::regex("penumbra stress: ([0-9]+) points, ([0-9]+) runs, ([0-9]+) failures, [0-9.]+ s")))
      << lines.back();
  const int points = std::stoi(m[1].str());
  EXPECT_EQ(std::stoi(m[3].str()), points);
  EXPECT_EQ(static_cast<int>(lines.size()) - 1, points);
  const std::regex fail("FAIL [a-z]+:[^ ]+ \\[none\\] time: [0-9]+\\.[0-9] s over the limit of [0-9.e+-]+ s");
  for (std::size_t i = 0; i + 1 < lines.size(); ++i) EXPECT_TRUE(std::regex_match(lines[i], fail)) << lines[i];
  EXPECT_NE(read_file(dir / "STRESS.md").find("**FAIL** time: "), std::string::npos);
}

TEST(CliStress, ReportUnderARegularFileFailsNamingIt) {
  const fs::path dir = test_dir();
  write_file(dir / "blocker", "a file where a folder should be");
  const std::string out = (dir / "blocker" / "STRESS.md").string();
  const CliRun r = run(quick_stress(out, "0"));
  EXPECT_EQ(r.code, 1) << describe(r);
  const std::string expected =
      "penumbra: error: cannot write '" + out + "': cannot create folder '" + (dir / "blocker").string() + "': Not a directory\n";
  ASSERT_GE(r.err.size(), expected.size()) << r.err;
  EXPECT_EQ(r.err.substr(r.err.size() - expected.size()), expected) << r.err;
  EXPECT_EQ(read_file(dir / "blocker"), "a file where a folder should be");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

// ---- info -------------------------------------------------------------------------------------

TEST(CliInfo, SceneIsRequired) {
  expect_cli11(run({"info"}), CLI::ExitCodes::RequiredError, "scene is required");
}

TEST(CliInfo, UnknownFlagAndBadValues) {
  expect_cli11(run({"info", "sphere", "--bogus"}), CLI::ExitCodes::ExtrasError, "The following argument was not expected: --bogus");
  expect_cli11(run({"info", "sphere", "--resolution", "0"}), CLI::ExitCodes::ValidationError,
               "--resolution: Value 0 not in range 1 to 100000");
  const CliRun r = run({"info", "sphere", "--format", "xml"});
  EXPECT_EQ(r.code, code(CLI::ExitCodes::ValidationError)) << describe(r);
  EXPECT_EQ(r.err.rfind("--format: xml not in {", 0), 0u) << r.err;
}

TEST(CliInfo, MissingUnreadableAndCorruptFiles) {
  const fs::path dir = test_dir();
  const std::string missing = (dir / "missing.gltf").string();
  expect_error(run({"info", missing}), 1, missing + ": cannot open: no such file");
  const fs::path folder = dir / "folder.glb";
  fs::create_directories(folder);
  expect_error(run({"info", folder.string()}), 1, folder.string() + ": cannot open: not a regular file");
  const std::string bad = (dir / "bad_accessor.gltf").string();
  write_file(bad, kBadAccessorGltf);
  expect_error(run({"info", bad}), 1, bad + ": meshes[0].primitives[0].attributes.POSITION: refers to accessors[7], but there are 0 accessors");
  const std::string junk = (dir / "junk.glb").string();
  write_file(junk, "this is not a binary glTF");
  const CliRun r = run({"info", junk});
  EXPECT_EQ(r.code, 1) << describe(r);
  EXPECT_EQ(r.err.rfind("penumbra: error: " + junk + ": JSON: parse error at line 1, column 2: ", 0), 0u) << r.err;
  EXPECT_EQ(r.out, "");
}

// README: warnings go to standard error (`penumbra: warning: ...`), and the run goes on.
TEST(CliInfo, WarningsGoToStandardErrorAndTheRunSucceeds) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "empty.gltf").string();
  write_file(path, R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{}]})");
  const CliRun r = run({"info", path});
  EXPECT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "penumbra: warning: " + path + ": no triangle meshes to draw\n");
  EXPECT_EQ(r.out.rfind("scene ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find(": 0 meshes\n"), std::string::npos) << r.out;
}

TEST(CliInfo, TextDescribesEveryMesh) {
  const CliRun r = run({"info", "sphere"});
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_GE(lines.size(), 4u) << r.out;
  std::smatch m;
  ASSERT_TRUE(std::regex_match(lines[0], m, std::regex("scene sphere: ([0-9]+) meshes"))) << lines[0];
  const int meshes = std::stoi(m[1].str());
  EXPECT_GE(meshes, 1);
  EXPECT_EQ(lines[1].rfind("  camera: eye (", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("  light: ", 0), 0u) << lines[2];
  int mesh_lines = 0, closed_lines = 0;
  for (const auto& l : lines) {
    mesh_lines += l.rfind("mesh ", 0) == 0;
    closed_lines += l == "  closed: yes" || l == "  closed: no";
  }
  EXPECT_EQ(mesh_lines, meshes) << r.out;
  EXPECT_EQ(closed_lines, meshes) << r.out;
  EXPECT_EQ(static_cast<int>(lines.size()), 3 + 5 * meshes) << r.out;
}

TEST(CliInfo, JsonIsOneObjectPerMeshWithTheDocumentedKeys) {
  const CliRun text = run({"info", "sphere"});
  const CliRun r = run({"info", "sphere", "--format", "json"});
  ASSERT_EQ(r.code, 0) << describe(r);
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> lines = lines_of(r.out);
  std::size_t meshes = 0;
  for (const auto& l : lines_of(text.out)) meshes += l.rfind("mesh ", 0) == 0;
  ASSERT_EQ(lines.size(), meshes) << r.out;
  const std::vector<std::string> keys = {"name", "triangles", "vertices", "welded_vertices", "bounds_min", "bounds_max",
                                         "boundary_edges", "nonmanifold_edges", "misoriented_edges", "degenerate_triangles",
                                         "closed", "casts_shadow"};
  for (const auto& l : lines) {
    const nlohmann::ordered_json j = nlohmann::ordered_json::parse(l);
    std::vector<std::string> got;
    for (const auto& [k, v] : j.items()) got.push_back(k);
    EXPECT_EQ(got, keys) << l;
    EXPECT_GT(j.at("triangles").get<int>(), 0);
    EXPECT_EQ(j.at("bounds_min").size(), 3u);
    EXPECT_TRUE(j.at("closed").is_boolean());
  }
}

// ---- the app's atomic text writer (app::write_text: the stress report, the sweep's tables) -----
// Failures that happen for root too (CI runs as root): each throws naming the path, keeps what
// was there and leaves no temporary.

TEST(WriteText, WritesAndReplaces) {
  const fs::path dir = test_dir();
  const std::string path = (dir / "sub" / "r.md").string();
  app::write_text(path, "one");
  app::write_text(path, "two");
  EXPECT_EQ(read_file(path), "two");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

TEST(WriteText, DestinationThatIsAFolderThrowsAndKeepsIt) {
  const fs::path dir = test_dir();
  const fs::path dest = dir / "taken.md";
  fs::create_directories(dest);
  write_file(dest / "keep.txt", "keep me");
  try {
    app::write_text(dest.string(), "report");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("'" + dest.string() + "'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(dest / "keep.txt"), "keep me");
  EXPECT_TRUE(temp_files_in(dir).empty()) << temp_files_in(dir).front();
}

TEST(WriteText, ParentThatIsAFileThrowsNamingThePath) {
  const fs::path dir = test_dir();
  write_file(dir / "blocker", "a file where a folder should be");
  const std::string path = (dir / "blocker" / "r.md").string();
  try {
    app::write_text(path, "report");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot write '" + path + "': cannot create folder '" + (dir / "blocker").string() + "': Not a directory");
  }
  EXPECT_EQ(read_file(dir / "blocker"), "a file where a folder should be");
  EXPECT_TRUE(temp_files_in(dir).empty());
}

// A destination name of 250 bytes is a valid name, its temporary (".tmp<pid>" appended) is over
// NAME_MAX (255): the temporary cannot be created, whoever runs the test.
TEST(WriteText, TemporaryThatCannotBeCreatedThrowsAndKeepsTheOldFile) {
  const fs::path dir = test_dir();
  const fs::path dest = dir / (std::string(247, 'r') + ".md");
  ASSERT_EQ(dest.filename().string().size(), 250u);
  write_file(dest, "the old report");
  try {
    app::write_text(dest.string(), "the new report");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write '" + dest.string() + "': File name too long");
  }
  EXPECT_EQ(read_file(dest), "the old report");
  EXPECT_TRUE(temp_files_in(dir).empty());
}
