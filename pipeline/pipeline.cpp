// The non-template parts of Pipeline: construction, threads, statistics.
#include "pipeline/draw.h"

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

}  // namespace penumbra
