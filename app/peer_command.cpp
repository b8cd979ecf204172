// `penumbra bench --peer`: penumbra and Mesa llvmpipe in alternation, and the ratio table.
#include "app/peer_command.h"
#include "app/cli_common.h"

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "app/bench_command.h"
#include "app/table.h"
#include "shaders/basic.h"
#include "shadows/frame.h"

namespace penumbra::app {

namespace {

// Penumbra's `depth` row: what the peer's `depth` does, a depth-only pass of every object
// (back faces culled, depth test Less) into the frame's D32F buffer, cleared first. Timed as
// run_bench times a technique: one warm-up frame, then the median of `frames`.
double time_depth_only(const scene::Scene& sc, int width, int height, int threads, int frames) {
  const shadows::PreparedScene ps = shadows::prepare(sc);
  Pipeline p(PipelineOptions{.threads = threads});
  Framebuffer fb = shadows::make_frame_buffer(width, height);
  const shadows::CameraMatrices cam = shadows::camera_matrices(ps.camera, width, height);
  DrawState st;
  st.depth.test = true;
  st.raster.cull = CullMode::Back;
  std::vector<double> ms;
  for (int f = -1; f < std::max(1, frames); ++f) {
    const auto t0 = shadows::Clock::now();
    fb.clear_depth(1.0f);
    for (const auto& obj : ps.objects)
      p.draw(fb, st, obj.view(), shaders::DepthVS{cam.view_projection * obj.model}, shaders::DepthOnlyFS{});
    const double t = shadows::ms_since(t0);
    if (f >= 0) ms.push_back(t);
  }
  return median_of(ms);
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (const char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

struct PeerResult {
  double median_ms = 0;
  std::string renderer;
};

PeerResult run_peer_once(const std::string& exe, const std::string& algo, const PeerBenchOptions& o) {
  const std::string cmd = shell_quote(exe) + " --algo " + algo + " --res " + std::to_string(o.width) + "x" +
                          std::to_string(o.height) + " --threads " + std::to_string(o.threads) + " --frames " +
                          std::to_string(o.frames) + " --scene " + shell_quote(o.scene_name);
  std::FILE* f = popen(cmd.c_str(), "r");
  if (!f) throw std::runtime_error("cannot start the peer: " + cmd);
  std::string out;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) out.append(buf, n);
  const int status = pclose(f);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the peer failed (" + cmd + "): exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "; its message is above");
  // The last non-empty line is the JSON object.
  std::istringstream lines(out);
  std::string line, last;
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(last);
  } catch (const std::exception&) {
    throw std::runtime_error("the peer (" + cmd + ") printed no JSON line: '" + last + "'");
  }
  if (!j.contains("median_ms") || !j["median_ms"].is_number())
    throw std::runtime_error("the peer (" + cmd + ") printed no median_ms: '" + last + "'");
  PeerResult r;
  r.median_ms = j["median_ms"].get<double>();
  if (j.contains("renderer") && j["renderer"].is_string()) r.renderer = j["renderer"].get<std::string>();
  return r;
}

std::string fixed(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace

const std::vector<std::string>& peer_algorithms() {
  static const std::vector<std::string> names = {"depth", "shadowmap", "pcf", "pcss", "sv-zfail"};
  return names;
}

std::string find_peer_exe(const std::string& given) {
  namespace fs = std::filesystem;
  const char* how =
      "The llvmpipe peer is optional: CMake builds bench/penumbra_peer only when it finds Debian's EGL and GL "
      "development packages (apt-get install libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0, or "
      "PENUMBRA_PEER=1 cmake/setup.sh), then re-run cmake and `cmake --build BUILD --target penumbra_peer`; or pass "
      "--peer-exe PATH";
  if (!given.empty()) {
    if (!fs::is_regular_file(given)) throw std::runtime_error("--peer-exe: '" + given + "' is not a file. " + how);
    return given;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error(std::string("cannot locate the running penumbra binary to find the peer next to it. ") + how);
  const fs::path peer = self.parent_path() / "bench" / "penumbra_peer";
  if (!fs::is_regular_file(peer))
    throw std::runtime_error("the llvmpipe peer is not built: " + peer.string() + " does not exist. " + how);
  return peer.string();
}

std::vector<PeerRow> run_peer_bench(const scene::Scene& sc, const PeerBenchOptions& o) {
  const std::vector<std::string>& algos = o.algorithms.empty() ? peer_algorithms() : o.algorithms;
  for (const auto& a : algos)
    if (std::find(peer_algorithms().begin(), peer_algorithms().end(), a) == peer_algorithms().end())
      throw std::invalid_argument("--peer: the peer has no algorithm '" + a + "' (shared: depth, shadowmap, pcf, pcss, sv-zfail)");
  if (o.rounds < 1) throw std::invalid_argument("--peer-rounds must be at least 1");
  const std::string exe = find_peer_exe(o.peer_exe);
  std::vector<PeerRow> rows(algos.size());
  for (std::size_t i = 0; i < algos.size(); ++i) rows[i].algo = algos[i];
  for (int round = 0; round < o.rounds; ++round) {
    for (auto& row : rows) {
      double pen = 0.0;
      if (row.algo == "depth") {
        pen = time_depth_only(sc, o.width, o.height, o.threads, o.frames);
      } else {
        BenchConfig c;
        c.algo.algo = row.algo;   // every knob at its default: the peer's settings
        c.scene_name = o.scene_name;
        c.width = o.width;
        c.height = o.height;
        c.threads = o.threads;
        c.frames = o.frames;
        pen = run_bench(sc, c).median_ms;
      }
      row.penumbra_ms.push_back(pen);
      const PeerResult peer = run_peer_once(exe, row.algo, o);
      row.peer_ms.push_back(peer.median_ms);
      row.renderer = peer.renderer;
      if (o.progress)
        o.progress("round " + std::to_string(round + 1) + "/" + std::to_string(o.rounds) + " " + row.algo + ": penumbra " +
                   fixed(pen, 2) + " ms, llvmpipe " + fixed(peer.median_ms, 2) + " ms");
    }
  }
  for (auto& row : rows) {
    row.penumbra_median_ms = median_of(row.penumbra_ms);
    row.peer_median_ms = median_of(row.peer_ms);
    row.ratio = row.penumbra_median_ms > 0 ? row.peer_median_ms / row.penumbra_median_ms : 0.0;
    row.ratio_min = row.ratio_max = row.penumbra_ms[0] > 0 ? row.peer_ms[0] / row.penumbra_ms[0] : 0.0;
    for (std::size_t k = 0; k < row.penumbra_ms.size(); ++k) {
      const double r = row.penumbra_ms[k] > 0 ? row.peer_ms[k] / row.penumbra_ms[k] : 0.0;
      row.ratio_min = std::min(row.ratio_min, r);
      row.ratio_max = std::max(row.ratio_max, r);
    }
  }
  return rows;
}

std::string peer_table_markdown(const std::vector<PeerRow>& rows, const PeerBenchOptions& o) {
  std::ostringstream s;
  s << "penumbra vs llvmpipe: scene " << o.scene_name << ", " << o.width << "x" << o.height << ", " << o.threads
    << " threads, median of " << o.frames << " frames per measurement, " << o.rounds
    << " rounds in alternation (penumbra, llvmpipe, ...); load average " << load_average() << " at the end\n";
  if (!rows.empty() && !rows[0].renderer.empty()) s << "peer renderer: " << rows[0].renderer << "\n";
  Table t({"algo", "res", "threads", "penumbra ms", "llvmpipe ms", "llvmpipe / penumbra", "per-round range", "target >= 2"});
  for (const auto& r : rows)
    t.add({r.algo, std::to_string(o.width) + "x" + std::to_string(o.height), std::to_string(o.threads), fixed(r.penumbra_median_ms, 2),
           fixed(r.peer_median_ms, 2), fixed(r.ratio, 2), fixed(r.ratio_min, 2) + " .. " + fixed(r.ratio_max, 2),
           r.ratio >= 2.0 ? "met" : "not met"});
  s << "\n" << t.markdown();
  return s.str();
}

}  // namespace penumbra::app
