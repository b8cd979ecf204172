// `penumbra bench --peer` (issue 8) without GL: a stand-in peer script records its arguments and
// prints a fixed JSON line, so the alternation, the argument passing, the parsing, the errors
// and the table are checked on any machine. The real peer (bench/peer/) is never run here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/peer_command.h"
#include "scene/load.h"

using namespace penumbra;
using namespace penumbra::app;

namespace {

namespace fs = std::filesystem;

fs::path out_dir() {
  const fs::path d = fs::path(PENUMBRA_TEST_OUT_DIR) / "peer_command";
  fs::create_directories(d);
  return d;
}

// An executable shell script at out_dir()/name.
std::string script(const std::string& name, const std::string& body) {
  const fs::path p = out_dir() / name;
  {
    std::ofstream f(p);
    f << "#!/bin/sh\n" << body;
  }
  fs::permissions(p, fs::perms::owner_all, fs::perm_options::add);
  return p.string();
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::string> v;
  for (std::string l; std::getline(f, l);) v.push_back(l);
  return v;
}

scene::Scene small_scene() {
  scene::SceneOptions so;
  so.resolution = 4;
  return scene::load_scene("sphere", so);
}

PeerBenchOptions small_options(const std::string& exe) {
  PeerBenchOptions o;
  o.algorithms = {"depth", "sv-zfail"};
  o.scene_name = "sphere";
  o.width = 32;
  o.height = 24;
  o.threads = 1;
  o.frames = 1;
  o.rounds = 2;
  o.peer_exe = exe;
  return o;
}

}  // namespace

TEST(PeerCommand, AlternatesPassesTheSettingsAndParsesThePeer) {
  const fs::path args = out_dir() / "args.txt";
  fs::remove(args);
  const std::string exe = script("fake_peer.sh", "echo \"$@\" >> '" + args.string() +
                                                     "'\necho 'a line that is not JSON'\n"
                                                     "echo '{\"algo\":\"x\",\"median_ms\":12.5,\"renderer\":\"fake gl\"}'\n");
  const std::vector<PeerRow> rows = run_peer_bench(small_scene(), small_options(exe));
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].algo, "depth");
  EXPECT_EQ(rows[1].algo, "sv-zfail");
  // Round by round, algorithm by algorithm: depth, sv-zfail, depth, sv-zfail.
  const std::vector<std::string> expected_args = {
      "--algo depth --res 32x24 --threads 1 --frames 1 --scene sphere",
      "--algo sv-zfail --res 32x24 --threads 1 --frames 1 --scene sphere",
      "--algo depth --res 32x24 --threads 1 --frames 1 --scene sphere",
      "--algo sv-zfail --res 32x24 --threads 1 --frames 1 --scene sphere",
  };
  EXPECT_EQ(read_lines(args), expected_args);
  for (const auto& r : rows) {
    ASSERT_EQ(r.peer_ms.size(), 2u);
    ASSERT_EQ(r.penumbra_ms.size(), 2u);
    EXPECT_EQ(r.peer_ms[0], 12.5);
    EXPECT_EQ(r.peer_ms[1], 12.5);
    EXPECT_EQ(r.peer_median_ms, 12.5);
    EXPECT_EQ(r.renderer, "fake gl");
    // Penumbra's own times are measured: present and non-negative, not bounded.
    EXPECT_GE(r.penumbra_ms[0], 0.0);
    EXPECT_GE(r.penumbra_ms[1], 0.0);
    // Two rounds: the median is their mean; the ratio is the peer's over it.
    const double pen = 0.5 * (r.penumbra_ms[0] + r.penumbra_ms[1]);
    EXPECT_DOUBLE_EQ(r.penumbra_median_ms, pen);
    EXPECT_DOUBLE_EQ(r.ratio, 12.5 / pen);
    EXPECT_LE(r.ratio_min, r.ratio);
    EXPECT_GE(r.ratio_max, r.ratio);
  }
}

TEST(PeerCommand, AFailingPeerIsAnError) {
  const std::string exe = script("failing_peer.sh", "echo 'penumbra_peer: error: no EGL' >&2\nexit 3\n");
  PeerBenchOptions o = small_options(exe);
  o.algorithms = {"depth"};
  o.rounds = 1;
  try {
    run_peer_bench(small_scene(), o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 3"), std::string::npos) << e.what();
  }
}

TEST(PeerCommand, APeerWithoutJsonIsAnError) {
  const std::string exe = script("silent_peer.sh", "echo hello\n");
  PeerBenchOptions o = small_options(exe);
  o.algorithms = {"depth"};
  o.rounds = 1;
  try {
    run_peer_bench(small_scene(), o);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("printed no JSON line: 'hello'"), std::string::npos) << e.what();
  }
}

TEST(PeerCommand, RefusesAlgorithmsThePeerDoesNotHave) {
  PeerBenchOptions o = small_options(script("unused_peer.sh", "exit 0\n"));
  o.algorithms = {"accum"};
  EXPECT_THROW(run_peer_bench(small_scene(), o), std::invalid_argument);
}

TEST(PeerCommand, AMissingPeerSaysHowToBuildIt) {
  try {
    find_peer_exe((out_dir() / "no_such_peer").string());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no_such_peer"), std::string::npos) << m;
    EXPECT_NE(m.find("libegl-dev"), std::string::npos) << m;
  }
}

TEST(PeerCommand, TableShowsMediansRatioAndTarget) {
  PeerRow a;
  a.algo = "pcf";
  a.penumbra_median_ms = 10.0;
  a.peer_median_ms = 25.0;
  a.ratio = 2.5;
  a.ratio_min = 2.0;
  a.ratio_max = 3.0;
  PeerRow b = a;
  b.algo = "pcss";
  b.peer_median_ms = 15.0;
  b.ratio = 1.5;
  PeerBenchOptions o;
  o.width = 640;
  o.height = 480;
  o.threads = 2;
  const std::string t = peer_table_markdown({a, b}, o);
  EXPECT_NE(t.find("| pcf | 640x480 | 2 | 10.00 | 25.00 | 2.50 | 2.00 .. 3.00 | met |"), std::string::npos) << t;
  EXPECT_NE(t.find("| pcss | 640x480 | 2 | 10.00 | 15.00 | 1.50 | 2.00 .. 3.00 | not met |"), std::string::npos) << t;
}
