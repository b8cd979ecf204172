// A test's frame: a framebuffer and pipeline that remember their commands, so a failing probe
// can replay them with a record watching the failing pixel and say why it got its value.
//
//   testkit::Frame f(64, 64);
//   f.clear_color({0, 0, 0, 1});
//   f.draw("floor", state, mesh, MyVS{mvp}, MyFS{});
//   EXPECT_TRUE(testkit::probe_color(f, {10, 20}, {1, 0, 0, 1}));   // testing/probe.h
//
// Replay relies on design contract 1 (a frame is a pure function of its inputs): the commands
// run again, one thread, into a fresh framebuffer. So the data the draws read (vertex and index
// arrays, textures a shader points to) must outlive the Frame and not change after the draw;
// Frame::keep() owns copies for that. Writes made directly to fb() are not replayed.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/draw.h"
#include "testing/history.h"

namespace penumbra::testkit {

class Frame {
 public:
  explicit Frame(const FramebufferDesc& desc, PipelineOptions options = default_options());
  Frame(int width, int height, PipelineOptions options = default_options())
      : Frame(FramebufferDesc{width, height}, options) {}
  Frame(const Frame&) = delete;
  Frame& operator=(const Frame&) = delete;

  // Two threads: the tiled, threaded path our renders use (the bytes are the same for any count).
  static PipelineOptions default_options() {
    PipelineOptions o;
    o.threads = 2;
    return o;
  }

  Framebuffer& fb() { return fb_; }
  const Framebuffer& fb() const { return fb_; }
  const ColorTarget& color(int i = 0) const { return fb_.color(i); }
  Pipeline& pipeline() { return pipeline_; }
  int width() const { return fb_.width(); }
  int height() const { return fb_.height(); }

  void clear_color(glm::vec4 c, int target = 0);
  void clear_depth(float d = 1.0f);
  void clear_stencil(std::uint8_t s = 0);

  template <class Vertex, class VS, class FS>
  DrawStats draw(const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const FS& fs) {
    return draw(std::string(), st, mesh, vs, NoGeometryShader{}, fs);
  }
  template <class Vertex, class VS, class GS, class FS>
  DrawStats draw(const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const GS& gs, const FS& fs) {
    return draw(std::string(), st, mesh, vs, gs, fs);
  }
  template <class Vertex, class VS, class FS>
  DrawStats draw(std::string label, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const FS& fs) {
    return draw(std::move(label), st, mesh, vs, NoGeometryShader{}, fs);
  }
  // The shaders are copied (they are the draw's uniforms); the mesh view is not.
  template <class Vertex, class VS, class GS, class FS>
  DrawStats draw(std::string label, const DrawState& st, const MeshView<Vertex>& mesh, const VS& vs, const GS& gs,
                 const FS& fs) {
    Command c;
    c.label = "draw " + std::to_string(draws_) + (label.empty() ? std::string() : " \"" + label + "\"") + " (" +
              to_string(mesh.topology) + ")";
    ++draws_;
    c.is_draw = true;
    c.state = st;
    c.run = [st, mesh, vs, gs, fs](Pipeline& p, Framebuffer& fb) { return p.draw(fb, st, mesh, vs, gs, fs); };
    return run(std::move(c));
  }

  // Owns a copy of `data` for as long as the frame lives and returns a view of it, for meshes
  // built inside a test helper: f.draw(st, MeshView<V>{f.keep(make_vertices())}, ...).
  template <class T>
  std::span<const T> keep(std::vector<T> data) {
    auto p = std::make_shared<std::vector<T>>(std::move(data));
    kept_.push_back(p);
    return std::span<const T>(*p);
  }

  // Every command replayed with a record watching `pixel`: what each one did there.
  std::vector<CommandHistory> replay(glm::ivec2 pixel) const;
  // format_history of replay(pixel).
  std::string history(glm::ivec2 pixel) const;

 private:
  struct Command {
    std::string label;
    bool is_draw = false;
    DrawState state;
    std::function<DrawStats(Pipeline&, Framebuffer&)> run;
  };
  DrawStats run(Command c);

  FramebufferDesc desc_;
  PipelineOptions options_;
  Framebuffer fb_;
  Pipeline pipeline_;
  std::vector<Command> commands_;
  std::vector<std::shared_ptr<const void>> kept_;
  int draws_ = 0;
};

}  // namespace penumbra::testkit
