// Settings descriptors: every knob of a technique's settings struct declared once, with its
// command-line name, range and help, beside the struct; its default is the struct's member
// initializer. The command line, the bench and the technique registry read these lists.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace penumbra::shadows {

// A knob's value as given: a switch that was set, a number of the field's own type, or the name
// of a choice.
using KnobValue = std::variant<bool, int, std::uint32_t, float, std::string>;

enum class KnobKind : std::uint8_t {
  Flag,     // a switch without a value (`--poisson`, `--no-early-out`)
  Int,      // int in [lo, hi]
  UInt,     // std::uint32_t
  Float,    // float, in [lo, hi] when ranged
  Choice,   // one of `choices` (an enum by name)
};

// What the command line and the documentation need of a knob.
struct KnobInfo {
  std::string flag;                   // "--pcf", as users type it
  std::string help;
  KnobKind kind = KnobKind::Int;
  bool ranged = false;
  double lo = 0.0, hi = 0.0;          // Int and Float, when ranged (exact for int and float)
  std::vector<std::string> choices;   // Choice
};

// One knob of settings struct S: its description, how a value is stored into S (throws
// std::invalid_argument naming the flag on a value of the wrong kind or outside the range), and
// S's value as a knob value (a switch: whether S holds what giving it sets).
template <class S>
struct Knob {
  KnobInfo info;
  std::function<void(S&, const KnobValue&)> set;
  std::function<KnobValue(const S&)> get;
};

template <class S>
using KnobList = std::vector<Knob<S>>;

// The values given for one frame's knobs, by flag; knobs not given keep their defaults.
class KnobValues {
 public:
  void set(const std::string& flag, KnobValue v) { values_[flag] = std::move(v); }
  const KnobValue* find(const std::string& flag) const {
    const auto it = values_.find(flag);
    return it == values_.end() ? nullptr : &it->second;
  }
  void erase(const std::string& flag) { values_.erase(flag); }
  const std::map<std::string, KnobValue>& all() const { return values_; }

 private:
  std::map<std::string, KnobValue> values_;
};

// Stores into s every value given for one of `knobs` (a flag several knobs share sets each).
template <class S>
void apply_knobs(const KnobList<S>& knobs, const KnobValues& values, S& s) {
  for (const Knob<S>& k : knobs)
    if (const KnobValue* v = values.find(k.info.flag)) k.set(s, *v);
}

// The spelling of a value: "3", "1.5", "gs"; "true" or "false" for a switch.
std::string knob_text(const KnobValue& v);

// Knob values in the order they are spelled (a bench row's knobs, a sweep grid's point), by flag.
using KnobSequence = std::vector<std::pair<std::string, KnobValue>>;
// As the command line spells them: "--shadow-res 2048 --pcf 5"; a switch that is set is its flag
// alone, one that is not set is left out.
std::string knobs_text(const KnobSequence& knobs);

// Throws std::invalid_argument naming the flag when v is not of the knob's kind, outside its
// range, or not one of its choices: the one check of the command line, the bench and configure.
void check_knob_value(const KnobInfo& k, const KnobValue& v);

template <class S>
Knob<S> int_knob(std::string flag, int S::*m, int lo, int hi, std::string help) {
  Knob<S> k;
  k.info = {std::move(flag), std::move(help), KnobKind::Int, true, double(lo), double(hi), {}};
  k.set = [info = k.info, m](S& s, const KnobValue& v) {
    check_knob_value(info, v);
    s.*m = std::get<int>(v);
  };
  k.get = [m](const S& s) { return KnobValue(s.*m); };
  return k;
}

template <class S>
Knob<S> uint_knob(std::string flag, std::uint32_t S::*m, std::string help) {
  Knob<S> k;
  k.info = {std::move(flag), std::move(help), KnobKind::UInt, false, 0.0, 0.0, {}};
  k.set = [info = k.info, m](S& s, const KnobValue& v) {
    check_knob_value(info, v);
    s.*m = std::get<std::uint32_t>(v);
  };
  k.get = [m](const S& s) { return KnobValue(s.*m); };
  return k;
}

// A float knob; with lo < hi, also its range.
template <class S>
Knob<S> float_knob(std::string flag, float S::*m, std::string help, float lo = 0.0f, float hi = 0.0f) {
  Knob<S> k;
  k.info = {std::move(flag), std::move(help), KnobKind::Float, lo < hi, double(lo), double(hi), {}};
  k.set = [info = k.info, m](S& s, const KnobValue& v) {
    check_knob_value(info, v);
    s.*m = std::get<float>(v);
  };
  k.get = [m](const S& s) { return KnobValue(s.*m); };
  return k;
}

// A switch that sets the field to `when_given` (true: `--poisson`; false: the `--no-...`
// switches that turn a skip or an option off).
template <class S>
Knob<S> switch_knob(std::string flag, bool S::*m, bool when_given, std::string help) {
  Knob<S> k;
  k.info = {std::move(flag), std::move(help), KnobKind::Flag, false, 0.0, 0.0, {}};
  k.set = [info = k.info, m, when_given](S& s, const KnobValue& v) {
    check_knob_value(info, v);
    if (std::get<bool>(v)) s.*m = when_given;
  };
  k.get = [m, when_given](const S& s) { return KnobValue(s.*m == when_given); };
  return k;
}

// An enum chosen by name; `names` lists every choice in the order help shows them.
template <class S, class E>
Knob<S> choice_knob(std::string flag, E S::*m, std::vector<std::pair<std::string, E>> names, std::string help) {
  Knob<S> k;
  std::vector<std::string> choices;
  for (const auto& n : names) choices.push_back(n.first);
  k.info = {std::move(flag), std::move(help), KnobKind::Choice, false, 0.0, 0.0, std::move(choices)};
  k.set = [info = k.info, m, names](S& s, const KnobValue& v) {
    check_knob_value(info, v);
    for (const auto& n : names)
      if (n.first == std::get<std::string>(v)) s.*m = n.second;
  };
  k.get = [m, names](const S& s) {
    for (const auto& n : names)
      if (n.second == s.*m) return KnobValue(n.first);
    return KnobValue(std::string());
  };
  return k;
}

// The knobs of a settings struct nested in another (AccumSettings::maps), as knobs of the outer.
template <class Outer, class Inner>
KnobList<Outer> nested_knobs(Inner Outer::*m, const KnobList<Inner>& inner) {
  KnobList<Outer> out;
  for (const Knob<Inner>& k : inner) {
    Knob<Outer> o;
    o.info = k.info;
    o.set = [m, set = k.set](Outer& s, const KnobValue& v) { set(s.*m, v); };
    o.get = [m, get = k.get](const Outer& s) { return get(s.*m); };
    out.push_back(std::move(o));
  }
  return out;
}

template <class S>
KnobList<S> concat(KnobList<S> a, const KnobList<S>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Knobs that several settings structs share, so each flag's help is written once.
template <class S>
Knob<S> cull_casters_knob(bool S::*m) {
  return switch_knob<S>("--no-caster-culling", m, false,
                        "Draw every caster: shadow volumes that cannot reach the view, shadow-map casters whose texels no "
                        "visible fragment reads, wedges that cannot reach the view (the skip's image is identical)");
}
template <class S>
Knob<S> seed_knob(std::uint32_t S::*m) {
  return uint_knob<S>("--seed", m, "Seed of every sampling pattern");
}

}  // namespace penumbra::shadows
