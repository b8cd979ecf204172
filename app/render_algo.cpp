// Algorithm options -> the registry's technique, configured -> one frame.
#include "app/render_algo.h"

#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace penumbra::app {

namespace {

// Every knob, read again from the registry when a technique was registered since.
const shadows::KnobEntry* find_knob(const std::string& flag) {
  static thread_local std::size_t registered = 0;
  static thread_local std::vector<shadows::KnobEntry> knobs;
  if (registered != shadows::techniques().size()) {
    knobs = shadows::all_knobs();
    registered = shadows::techniques().size();
  }
  for (const auto& k : knobs)
    if (k.info.flag == flag) return &k;
  return nullptr;
}

const shadows::KnobEntry& knob(const std::string& flag) {
  if (const shadows::KnobEntry* k = find_knob(flag)) return *k;
  throw std::invalid_argument("unknown knob '" + flag + "'");
}

// A knob's value from its command-line text, converted by CLI11 as the option would convert it.
shadows::KnobValue from_text(const shadows::KnobInfo& k, const std::string& text) {
  auto convert = [&](auto out) {
    if (!CLI::detail::lexical_cast(text, out)) throw std::invalid_argument(k.flag + ": '" + text + "' is not a number");
    return shadows::KnobValue(out);
  };
  switch (k.kind) {
    case shadows::KnobKind::Flag: return true;
    case shadows::KnobKind::Int: return convert(int{});
    case shadows::KnobKind::UInt: return convert(std::uint32_t{});
    case shadows::KnobKind::Float: return convert(float{});
    case shadows::KnobKind::Choice: return text;
  }
  return text;
}

}  // namespace

shadows::KnobValue AlgoArgs::get(const std::string& flag) const {
  if (const shadows::KnobValue* v = knobs.find(flag)) return *v;
  return knob(flag).default_value;
}

void AlgoArgs::set(const std::string& flag, shadows::KnobValue v) {
  shadows::check_knob_value(knob(flag).info, v);
  knobs.set(flag, std::move(v));
}

std::vector<std::string> algorithm_names() {
  std::vector<std::string> names;
  for (const auto& t : shadows::techniques()) names.push_back(t.name);
  return names;
}

void add_algo_options(CLI::App* cmd, AlgoArgs& a) {
  cmd->add_option("--algo", a.algo, "Shadow algorithm")->check(CLI::IsMember(algorithm_names()))->capture_default_str();
  for (const shadows::KnobEntry& e : shadows::all_knobs()) {
    const shadows::KnobInfo& k = e.info;
    if (k.kind == shadows::KnobKind::Flag) {
      cmd->add_flag_callback(k.flag, [&a, flag = k.flag] { a.knobs.set(flag, true); }, k.help);
      continue;
    }
    CLI::Option* opt = nullptr;
    auto store = [&a, flag = k.flag](auto v) { a.knobs.set(flag, shadows::KnobValue(v)); };
    switch (k.kind) {
      case shadows::KnobKind::Int:
        opt = cmd->add_option_function<int>(k.flag, store, k.help);
        if (k.ranged) opt->check(CLI::Range(static_cast<int>(k.lo), static_cast<int>(k.hi)));
        break;
      case shadows::KnobKind::UInt: opt = cmd->add_option_function<std::uint32_t>(k.flag, store, k.help); break;
      case shadows::KnobKind::Float:
        opt = cmd->add_option_function<float>(k.flag, store, k.help);
        if (k.ranged) opt->check(CLI::Range(static_cast<float>(k.lo), static_cast<float>(k.hi)));
        break;
      default:
        opt = cmd->add_option_function<std::string>(k.flag, store, k.help)->check(CLI::IsMember(k.choices));
        break;
    }
    opt->default_str(shadows::knob_text(e.default_value));
  }
}

AlgoArgs parse_algo_args(const std::string& algo, const std::vector<std::string>& knobs, const std::string& context) {
  std::string text = "--algo " + algo;
  for (const auto& k : knobs) text += " " + k;
  try {
    if (!shadows::find_technique(algo)) throw std::invalid_argument("--algo: unknown algorithm '" + algo + "'");
    AlgoArgs a;
    a.algo = algo;
    for (std::size_t i = 0; i < knobs.size(); ++i) {
      const shadows::KnobEntry& e = knob(knobs[i]);
      if (e.info.kind == shadows::KnobKind::Flag) {
        a.set(e.info.flag, true);
        continue;
      }
      if (i + 1 >= knobs.size()) throw std::invalid_argument(e.info.flag + " needs a value");
      a.set(e.info.flag, from_text(e.info, knobs[++i]));
    }
    return a;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(context + ": cannot apply '" + text + "': " + e.what());
  }
}

AlgoArgs algo_args(const std::string& algo, const shadows::KnobSequence& knobs, const std::string& context) {
  try {
    if (!shadows::find_technique(algo)) throw std::invalid_argument("--algo: unknown algorithm '" + algo + "'");
    AlgoArgs a;
    a.algo = algo;
    for (const auto& [flag, v] : knobs) a.set(flag, v);
    return a;
  } catch (const std::invalid_argument& e) {
    const std::string text = shadows::knobs_text(knobs);
    throw std::invalid_argument(context + ": cannot apply '--algo " + algo + (text.empty() ? "" : " " + text) + "': " + e.what());
  }
}

struct TechniqueState::Impl {
  std::map<std::string, std::unique_ptr<shadows::Technique>> techniques;
};

TechniqueState::TechniqueState() : impl_(std::make_unique<Impl>()) {}
TechniqueState::~TechniqueState() = default;
const shadows::Technique* TechniqueState::find(const std::string& name) const {
  const auto it = impl_->techniques.find(name);
  return it == impl_->techniques.end() ? nullptr : it->second.get();
}

void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& sc,
                      const AlgoArgs& a, const shadows::FrameOptions& frame, shadows::PassTimes& t, FrameStats& stats) {
  static thread_local TechniqueState state;
  render_algorithm(p, fb, ps, sc, a, frame, t, stats, state);
}

void render_algorithm(Pipeline& p, Framebuffer& fb, const shadows::PreparedScene& ps, const scene::Scene& /*sc*/,
                      const AlgoArgs& a, const shadows::FrameOptions& frame, shadows::PassTimes& t, FrameStats& stats,
                      TechniqueState& state) {
  const shadows::TechniqueInfo* info = shadows::find_technique(a.algo);
  if (!info) throw std::invalid_argument("unknown algorithm '" + a.algo + "'");
  std::unique_ptr<shadows::Technique>& tech = state.impl().techniques[info->name];
  if (!tech) tech = info->make();
  shadows::FrameOptions o = frame;
  shadows::apply_knobs(shadows::frame_knobs(), a.knobs, o);
  tech->configure(a.knobs);
  tech->prepare(ps);
  shadows::TechniqueFrame f{p, fb, ps, o, t, stats};
  tech->render(f);
}

std::string stats_json(const std::string& algo, const shadows::PassTimes& t, const FrameStats& s, const std::string& extra) {
  nlohmann::ordered_json j;
  j["algo"] = algo;
  j["total_ms"] = t.total();
  for (const auto& [name, ms] : t.ms) j[name + "_ms"] = ms;
  for (const auto& [k, v] : s.values) j[k] = v;
  std::string out = j.dump();
  if (!extra.empty() && out.size() > 1) out = out.substr(0, out.size() - 1) + "," + extra + "}";
  return out;
}

}  // namespace penumbra::app
