// The technique registry: the built-in techniques, one line each, and those registered later.
#include "shadows/technique.h"

#include <cmath>
#include <cstdio>
#include <deque>
#include <set>
#include <stdexcept>

#include "shadows/accumulation.h"
#include "shadows/penumbra_wedge.h"
#include "shadows/shadow_map.h"
#include "shadows/shadow_volume.h"
#include "shadows/wedges_split.h"

namespace penumbra::shadows {

namespace {
std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
}  // namespace

std::string knob_text(const KnobValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const int* i = std::get_if<int>(&v)) return std::to_string(*i);
  if (const std::uint32_t* u = std::get_if<std::uint32_t>(&v)) return std::to_string(*u);
  if (const float* f = std::get_if<float>(&v)) return number_text(*f);
  return std::get<std::string>(v);
}

std::string knobs_text(const KnobSequence& knobs) {
  std::string s;
  for (const auto& [flag, v] : knobs) {
    if (const bool* b = std::get_if<bool>(&v)) {
      if (*b) s += (s.empty() ? "" : " ") + flag;
      continue;
    }
    s += (s.empty() ? "" : " ") + flag + " " + knob_text(v);
  }
  return s;
}

void check_knob_value(const KnobInfo& k, const KnobValue& v) {
  auto bad = [&](const std::string& why) { throw std::invalid_argument(k.flag + ": " + why); };
  auto range = [&](double x, const std::string& text) {
    if (k.ranged && !(x >= k.lo && x <= k.hi))
      bad(text + " is not in " + number_text(k.lo) + " to " + number_text(k.hi));
  };
  switch (k.kind) {
    case KnobKind::Flag:
      if (!std::holds_alternative<bool>(v)) bad("a switch takes no value");
      return;
    case KnobKind::Int:
      if (!std::holds_alternative<int>(v)) bad("needs a whole number");
      range(std::get<int>(v), std::to_string(std::get<int>(v)));
      return;
    case KnobKind::UInt:
      if (!std::holds_alternative<std::uint32_t>(v)) bad("needs a whole number >= 0");
      return;
    case KnobKind::Float:
      if (!std::holds_alternative<float>(v)) bad("needs a number");
      range(std::get<float>(v), number_text(std::get<float>(v)));
      return;
    case KnobKind::Choice: {
      if (!std::holds_alternative<std::string>(v)) bad("needs a name");
      std::string all;
      for (const auto& c : k.choices) {
        if (c == std::get<std::string>(v)) return;
        all += (all.empty() ? "" : ", ") + c;
      }
      bad("'" + std::get<std::string>(v) + "' is not one of " + all);
    }
  }
}

namespace {

std::deque<TechniqueInfo>& registry() {
  // The built-in techniques, in the order `--algo` lists them: one line each.
  static std::deque<TechniqueInfo> list = {
      unshadowed_technique(),
      shadow_map_technique(),
      pcf_technique(),
      pcss_technique(),
      shadow_volume_technique(VolumeCounting::ZPass),
      shadow_volume_technique(VolumeCounting::ZFail),
      accumulation_technique(),
      penumbra_wedge_technique(),
      wedge_split_technique(),
  };
  return list;
}

}  // namespace

const std::deque<TechniqueInfo>& techniques() { return registry(); }

const TechniqueInfo* find_technique(const std::string& name) {
  for (const TechniqueInfo& t : registry())
    if (t.name == name) return &t;
  return nullptr;
}

bool register_technique(TechniqueInfo info) {
  if (info.name.empty() || !info.make) throw std::invalid_argument("register_technique: a technique needs a name and a factory");
  if (find_technique(info.name)) throw std::invalid_argument("register_technique: '" + info.name + "' is taken");
  registry().push_back(std::move(info));
  return true;
}

const KnobList<FrameOptions>& frame_knobs() {
  static const KnobList<FrameOptions> k = {
      switch_knob<FrameOptions>("--no-touched-clears", &FrameOptions::clear_touched_only, false,
                                "Clear every tile of every buffer, also those no draw touched since the last clear (the "
                                "skip's image is identical)"),
  };
  return k;
}

std::vector<KnobEntry> all_knobs() {
  std::vector<KnobEntry> out;
  std::set<std::string> seen;
  for (const TechniqueInfo& t : registry())
    for (std::size_t i = 0; i < t.knobs.size(); ++i)
      if (seen.insert(t.knobs[i].flag).second) out.push_back({t.knobs[i], t.defaults[i]});
  const FrameOptions fo{};
  for (const auto& k : frame_knobs())
    if (seen.insert(k.info.flag).second) out.push_back({k.info, k.get(fo)});
  return out;
}

}  // namespace penumbra::shadows
