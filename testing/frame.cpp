// Frame: commands kept as closures, run once for the test and again, watched, for a history.
#include "testing/frame.h"

#include <sstream>

namespace penumbra::testkit {

Frame::Frame(const FramebufferDesc& desc, PipelineOptions options)
    : desc_(desc), options_(options), fb_(desc), pipeline_(options) {}

DrawStats Frame::run(Command c) {
  const DrawStats s = c.run(pipeline_, fb_);
  commands_.push_back(std::move(c));
  return s;
}

void Frame::clear_color(glm::vec4 c, int target) {
  Command cmd;
  std::ostringstream l;
  l << "clear colour " << target << " to (" << c.x << ", " << c.y << ", " << c.z << ", " << c.w << ")";
  cmd.label = l.str();
  cmd.run = [c, target](Pipeline&, Framebuffer& fb) {
    fb.clear_color(target, c);
    return DrawStats{};
  };
  run(std::move(cmd));
}

void Frame::clear_depth(float d) {
  Command cmd;
  cmd.label = "clear depth to " + std::to_string(d);
  cmd.run = [d](Pipeline&, Framebuffer& fb) {
    fb.clear_depth(d);
    return DrawStats{};
  };
  run(std::move(cmd));
}

void Frame::clear_stencil(std::uint8_t s) {
  Command cmd;
  cmd.label = "clear stencil to " + std::to_string(int(s));
  cmd.run = [s](Pipeline&, Framebuffer& fb) {
    fb.clear_stencil(s);
    return DrawStats{};
  };
  run(std::move(cmd));
}

std::vector<CommandHistory> Frame::replay(glm::ivec2 pixel) const {
  Framebuffer fb(desc_);
  PipelineOptions o = options_;
  o.threads = 1;
  Pipeline p(o);
  std::vector<CommandHistory> out;
  for (const Command& c : commands_) {
    CommandHistory h;
    h.label = c.label;
    h.is_draw = c.is_draw;
    h.state = c.state;
    h.fb_width = fb.width();
    h.fb_height = fb.height();
    h.before = pixel_value(fb, pixel);
    h.record.pixel = pixel;
    p.set_record(c.is_draw ? &h.record : nullptr);
    c.run(p, fb);
    p.set_record(nullptr);
    h.after = pixel_value(fb, pixel);
    out.push_back(std::move(h));
  }
  return out;
}

std::string Frame::history(glm::ivec2 pixel) const {
  if (pixel.x < 0 || pixel.y < 0 || pixel.x >= fb_.width() || pixel.y >= fb_.height())
    return "no history: pixel (" + std::to_string(pixel.x) + ", " + std::to_string(pixel.y) + ") is outside the " +
           std::to_string(fb_.width()) + "x" + std::to_string(fb_.height()) + " framebuffer\n";
  return format_history(pixel, replay(pixel));
}

}  // namespace penumbra::testkit
