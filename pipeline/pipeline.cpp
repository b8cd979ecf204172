// The non-template parts of Pipeline: construction, threads, statistics, frame work outside
// draws (clears, parallel_for, the depth-to-texture copy).
#include "pipeline/draw.h"

#include <sstream>
#include "pipeline/texture.h"

namespace penumbra {

DrawStats& DrawStats::operator+=(const DrawStats& o) {
  vertices_shaded += o.vertices_shaded;
  primitives_assembled += o.primitives_assembled;
  gs_invocations += o.gs_invocations;
  gs_vertices_emitted += o.gs_vertices_emitted;
  gs_vertices_dropped += o.gs_vertices_dropped;
  primitives_clipped += o.primitives_clipped;
  primitives_rejected += o.primitives_rejected;
  triangles_degenerate += o.triangles_degenerate;
  triangles_culled += o.triangles_culled;
  primitives_rasterized += o.primitives_rasterized;
  tiles_touched += o.tiles_touched;
  tiles_skipped += o.tiles_skipped;
  quads += o.quads;
  fragments += o.fragments;
  fragments_shaded += o.fragments_shaded;
  stencil_failed += o.stencil_failed;
  depth_failed += o.depth_failed;
  discarded += o.discarded;
  fragments_passed += o.fragments_passed;
  values_sanitized += o.values_sanitized;
  blocks_depth_rejected += o.blocks_depth_rejected;
  blocks_depth_passed += o.blocks_depth_passed;
  fragment_work_skipped = fragment_work_skipped || o.fragment_work_skipped;
  return *this;
}

Pipeline::Pipeline(PipelineOptions options) : options_(options), pool_(std::make_unique<ThreadPool>(options.threads)) {}
Pipeline::~Pipeline() = default;

int Pipeline::threads() const { return pool_->size(); }

void Pipeline::set_threads(int threads) {
  options_.threads = threads;
  if (threads != pool_->size() || threads <= 0) pool_ = std::make_unique<ThreadPool>(threads);
}

void Pipeline::set_options(const PipelineOptions& o) {
  const bool rebuild = o.threads != options_.threads;
  options_ = o;
  if (rebuild) pool_ = std::make_unique<ThreadPool>(o.threads);
}

void Pipeline::parallel_for(std::size_t n, const std::function<void(std::size_t)>& f, draw_profile::Phase profile_as) {
  namespace prof = draw_profile;
  prof::Tasks tasks(n);
  const std::uint64_t t0 = prof::now_ns();
  pool_->parallel_for(n, [&](std::size_t i, int) {
    const prof::TaskTimer busy(profile_as, tasks, i);
    f(i);
  });
  if constexpr (prof::kEnabled) {
    prof::totals().par_wall[profile_as].fetch_add(prof::now_ns() - t0, std::memory_order_relaxed);
    tasks.finish(profile_as);
  }
}

namespace {
ParallelFor runner(Pipeline& p, draw_profile::Phase phase = draw_profile::kClear) {
  return [&p, phase](std::size_t n, const std::function<void(std::size_t)>& f) { p.parallel_for(n, f, phase); };
}
}  // namespace

void Pipeline::clear_color(Framebuffer& fb, int target, glm::vec4 c, const DrawState* state) {
  const ParallelFor par = runner(*this);
  fb.clear_color(target, c, state, &par);
  if (observer_) {
    std::ostringstream w;
    w << "clear colour " << target << " to (" << c.x << ", " << c.y << ", " << c.z << ", " << c.w << ")";
    observer_->after_command(&fb, w.str());
  }
}

void Pipeline::clear_depth(Framebuffer& fb, float d, const DrawState* state) {
  const ParallelFor par = runner(*this);
  fb.clear_depth(d, state, &par);
  if (observer_) {
    std::ostringstream w;
    w << "clear depth to " << d;
    observer_->after_command(&fb, w.str());
  }
}

void Pipeline::clear_stencil(Framebuffer& fb, std::uint8_t s, const DrawState* state) {
  const ParallelFor par = runner(*this);
  fb.clear_stencil(s, state, &par);
  if (observer_) observer_->after_command(&fb, "clear stencil to " + std::to_string(s));
}

void Pipeline::copy_depth(Texture2D& texture, const Framebuffer& fb) {
  const ParallelFor par = runner(*this, draw_profile::kCopy);
  texture.copy_depth(fb, &par);
  if (observer_) observer_->after_command(&fb, "copy depth to a texture");
}

void Pipeline::copy_color(Texture2D& texture, const ColorTarget& target) {
  const ParallelFor par = runner(*this, draw_profile::kCopy);
  texture.copy_color(target, &par);
  if (observer_) observer_->after_command(nullptr, "copy a colour target to a texture");
}

}  // namespace penumbra
