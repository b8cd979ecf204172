// A frame's memory against its buffers (issue 8 target 4): for each algorithm and resolution,
// a forked child creates the pipeline and frame buffer and renders frames while a counting
// global operator new tracks the live heap bytes; the peak over the frames (above what was live
// before: the prepared scene) is compared with the byte size of the frame's buffers (the frame
// buffer's targets, depth and stencil, plus for shadow maps the depth render target and the
// texture it is copied to, and PCSS's min/max pyramid). Also reported: the child's peak RSS growth (getrusage).
//   bench_memory [--res WxH ...] [--frames N]   (default 640x480 and 1920x1080, 2 frames)
// Not counted: thread stacks (mmap) and allocators that bypass operator new (none in a frame).
#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "app/render_algo.h"
#include "scene/load.h"
#include "shaders/depth_range_pyramid.h"
#include "shadows/frame.h"

namespace {
std::atomic<long long> g_live{0}, g_peak{0};

void note_alloc(void* p) {
  if (!p) return;
  const long long n = static_cast<long long>(malloc_usable_size(p));
  const long long live = g_live.fetch_add(n, std::memory_order_relaxed) + n;
  long long peak = g_peak.load(std::memory_order_relaxed);
  while (live > peak && !g_peak.compare_exchange_weak(peak, live, std::memory_order_relaxed)) {}
}
void note_free(void* p) {
  if (p) g_live.fetch_sub(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
}
void* counted(std::size_t n, std::size_t align) {
  void* p = align <= alignof(std::max_align_t) ? std::malloc(n ? n : 1)
                                               : std::aligned_alloc(align, (std::max<std::size_t>(n, 1) + align - 1) / align * align);
  if (!p) throw std::bad_alloc();
  note_alloc(p);
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted(n, 0); }
void* operator new[](std::size_t n) { return counted(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted(n, static_cast<std::size_t>(a)); }
void operator delete(void* p) noexcept { note_free(p); std::free(p); }
void operator delete[](void* p) noexcept { note_free(p); std::free(p); }
void operator delete(void* p, std::size_t) noexcept { note_free(p); std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { note_free(p); std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { note_free(p); std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { note_free(p); std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { note_free(p); std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { note_free(p); std::free(p); }

using namespace penumbra;

namespace {

long rss_kb() {
  std::ifstream f("/proc/self/statm");
  long size = 0, resident = 0;
  f >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

struct Result {
  long long peak = 0, buffers = 0, after = 0;
  long rss_growth_kb = 0;
  double ms = 0;
};

Result measure(const scene::Scene& sc, const shadows::PreparedScene& ps, const std::string& algo, int w, int h, int frames) {
  Result r;
  app::AlgoArgs a;
  a.algo = algo;
  const long rss0 = rss_kb();
  const long long base = g_live.load();
  g_peak.store(base);
  {
    Pipeline p(PipelineOptions{.threads = 2});
    Framebuffer fb = shadows::make_frame_buffer(w, h);
    shadows::FrameOptions fo;
    fo.width = w;
    fo.height = h;
    for (int f = 0; f < frames; ++f) {
      shadows::PassTimes t;
      app::FrameStats st;
      app::render_algorithm(p, fb, ps, sc, a, fo, t, st);
      r.ms = t.total();
    }
    r.after = g_live.load() - base;
  }
  r.peak = g_peak.load() - base;
  const long long px = static_cast<long long>(w) * h;
  r.buffers = px * (4 + 4 + 16 + 4 + 1);  // RGBA8, R32F, RGBA32F, D32F, S8
  if (algo == "shadowmap" || algo == "pcf" || algo == "pcss") {
    const long long m = static_cast<long long>(a.shadow_res) * a.shadow_res;
    r.buffers += 2 * 4 * m;  // the D32F render target and the Depth32F texture
    // PCSS's early outs (on by default): the map's min/max pyramid, a third of its texels.
    if (algo == "pcss") r.buffers += static_cast<long long>(shaders::DepthRangePyramid::bytes_for(a.shadow_res, a.shadow_res));
  }
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  r.rss_growth_kb = u.ru_maxrss - rss0;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::pair<int, int>> res;
  int frames = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--res" && i + 1 < argc) {
      int w = 0, h = 0;
      if (std::sscanf(argv[++i], "%dx%d", &w, &h) != 2 || w < 1 || h < 1) {
        std::fprintf(stderr, "bench_memory: bad --res '%s' (want WxH)\n", argv[i]);
        return 2;
      }
      res.push_back({w, h});
    } else if (s == "--frames" && i + 1 < argc) {
      frames = std::atoi(argv[++i]);
      if (frames < 1) {
        std::fprintf(stderr, "bench_memory: --frames must be >= 1\n");
        return 2;
      }
    } else {
      std::fprintf(stderr, "usage: bench_memory [--res WxH ...] [--frames N]\n");
      return 2;
    }
  }
  if (res.empty()) res = {{640, 480}, {1920, 1080}};
  scene::SceneOptions so;
  so.light.radius = 0.3f;
  const scene::Scene sc = scene::load_scene("bunny", so);
  const shadows::PreparedScene ps = shadows::prepare(sc);
  std::printf("| res | algo | peak heap MB | buffers MB | peak / buffers | live after MB | peak RSS growth MB | frame ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  for (const auto& [w, h] : res)
    for (const std::string& algo : app::algorithm_names()) {
      int fd[2];
      if (pipe(fd) != 0) return 1;
      const pid_t pid = fork();
      if (pid == 0) {
        close(fd[0]);
        const Result r = measure(sc, ps, algo, w, h, frames);
        if (write(fd[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(1);
        _exit(0);
      }
      close(fd[1]);
      Result r;
      const bool ok = read(fd[0], &r, sizeof r) == static_cast<ssize_t>(sizeof r);
      close(fd[0]);
      int status = 0;
      waitpid(pid, &status, 0);
      if (!ok || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::printf("| %dx%d | %s | failed | | | | | |\n", w, h, algo.c_str());
        continue;
      }
      const double mb = 1.0 / (1024.0 * 1024.0);
      std::printf("| %dx%d | %s | %.1f | %.1f | %.2f | %.1f | %.1f | %.0f |\n", w, h, algo.c_str(), static_cast<double>(r.peak) * mb,
                  static_cast<double>(r.buffers) * mb, static_cast<double>(r.peak) / static_cast<double>(r.buffers),
                  static_cast<double>(r.after) * mb, static_cast<double>(r.rss_growth_kb) / 1024.0, r.ms);
      std::fflush(stdout);
    }
  return 0;
}
