#include "vibroheap/dem/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>

#include "vibroheap/core/error.hpp"
#include "vibroheap/io/output_file.hpp"

namespace vibroheap::dem {

namespace {

template <int D>
std::vector<double> flat(const std::vector<Vec<D>>& v) {
  std::vector<double> out(v.size() * D);
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int a = 0; a < D; ++a) out[k * D + a] = v[k][a];
  return out;
}
std::vector<double> flat(const std::vector<double>& v) { return v; }
template <class T>
std::vector<double> as_doubles(const std::vector<T>& v) {
  return std::vector<double>(v.begin(), v.end());
}

template <int D>
void unflat(const std::vector<double>& in, std::vector<Vec<D>>& v) {
  v.resize(in.size() / D);
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int a = 0; a < D; ++a) v[k][a] = in[k * D + a];
}
void unflat(const std::vector<double>& in, std::vector<double>& v) { v = in; }
template <class T>
void from_doubles(const std::vector<double>& in, std::vector<T>& v) {
  v.assign(in.size(), T{});
  for (std::size_t k = 0; k < in.size(); ++k) v[k] = static_cast<T>(in[k]);
}

// A checkpoint is read back as data from disk, not trusted: a damaged or hand-edited file must
// give an I/O error naming the array and the entry, never a crash or a run from nonsense.
std::string num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", x);
  return text;
}

[[noreturn]] void damaged(const std::string& group, const std::string& what) {
  throw Error(ErrorCategory::kIo, "checkpoint " + group + " is damaged: " + what +
                                      "\n  it cannot be resumed; start the run again (vibroheap run ... --overwrite)");
}

void require_finite(const std::vector<double>& v, const std::string& group, const std::string& name) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!std::isfinite(v[k])) damaged(group, name + "[" + std::to_string(k) + "] = " + num(v[k]) + " is not finite");
}

// Whole numbers in [lo, hi]: indices, counts and ids stored as doubles.
void require_whole(const std::vector<double>& v, double lo, double hi, const std::string& group, const std::string& name) {
  for (std::size_t k = 0; k < v.size(); ++k)
    if (!(v[k] >= lo && v[k] <= hi && v[k] == std::floor(v[k])))
      damaged(group, name + "[" + std::to_string(k) + "] = " + num(v[k]) + " is not a whole number in [" +
                         std::to_string(static_cast<long long>(lo)) + ", " + std::to_string(static_cast<long long>(hi)) + "]");
}

void require_size(const std::vector<double>& v, std::size_t n, const std::string& group, const std::string& name) {
  if (v.size() != n) damaged(group, name + " holds " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
}

void put(OutputFile& out, const std::string& path, const std::vector<double>& data) {
  out.write(path, std::span<const double>(data), "1");
}
std::vector<double> get(const InputFile& in, const std::string& path) {
  if (!in.exists(path)) damaged(path.substr(0, path.find('/', 1)), "it has no dataset " + path);
  return in.read_reals(path);
}

}  // namespace

double StudyState::number(const std::string& name) const { return values(name, 1)[0]; }

const std::vector<double>& StudyState::values(const std::string& name, std::size_t count, bool finite) const {
  auto it = numbers.find(name);
  if (it == numbers.end()) damaged("/study", "it has no study value '" + name + "'");
  if (count) require_size(it->second, count, "/study", "numbers/" + name);
  if (finite) require_finite(it->second, "/study", "numbers/" + name);
  return it->second;
}

std::int64_t StudyState::whole(const std::string& name, double lo, double hi) const {
  const std::vector<double>& v = values(name, 1);
  require_whole(v, lo, hi, "/study", "numbers/" + name);
  return static_cast<std::int64_t>(v[0]);
}

const std::string& StudyState::text(const std::string& name, const std::vector<std::string>& allowed) const {
  auto it = texts.find(name);
  if (it == texts.end()) damaged("/study", "it has no study text '" + name + "'");
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), it->second) == allowed.end())
    damaged("/study", "texts/" + name + " = '" + it->second + "' is not one of " + join(allowed));
  return it->second;
}

void NamedState::field(const std::string& name, double& value) {
  if (restoring_) value = state_.values(prefix_ + name, 1, false)[0];
  else state_.numbers[prefix_ + name] = {value};
}
void NamedState::field(const std::string& name, std::int64_t& value) {
  if (restoring_) value = state_.whole(prefix_ + name, -9.007199254740992e15, 9.007199254740992e15);
  else state_.numbers[prefix_ + name] = {static_cast<double>(value)};
}
void NamedState::field(const std::string& name, std::size_t& value) {
  if (restoring_) value = static_cast<std::size_t>(state_.whole(prefix_ + name, 0, 9.007199254740992e15));
  else state_.numbers[prefix_ + name] = {static_cast<double>(value)};
}
void NamedState::field(const std::string& name, std::vector<double>& values) {
  if (restoring_) values = state_.values(prefix_ + name, 0, false);
  else state_.numbers[prefix_ + name] = values;
}
void NamedState::field(const std::string& name, std::string& text) {
  if (restoring_) text = state_.text(prefix_ + name);
  else state_.texts[prefix_ + name] = text;
}

template <int D>
void write_dem_state(OutputFile& out, const std::string& group, const DemSimulation<D>& sim) {
  const Grains<D>& g = sim.grains();
  const ContactList<D>& c = sim.contacts();
  const DemClock& k = sim.clock();
  put(out, group + "/grains/position", flat(g.position));
  put(out, group + "/grains/velocity", flat(g.velocity));
  put(out, group + "/grains/force", flat(g.force));
  put(out, group + "/grains/omega", flat(g.omega));
  put(out, group + "/grains/torque", flat(g.torque));
  put(out, group + "/grains/radius", g.radius);
  put(out, group + "/grains/inv_mass", g.inv_mass);
  put(out, group + "/grains/inv_inertia", g.inv_inertia);
  put(out, group + "/grains/id", as_doubles(g.id));
  put(out, group + "/grains/anchor", flat(g.anchor));
  put(out, group + "/grains/prescribed", {static_cast<double>(g.prescribed)});
  put(out, group + "/contacts/first", as_doubles(c.first));
  put(out, group + "/contacts/partner", as_doubles(c.partner));
  put(out, group + "/contacts/history", flat(c.history));
  put(out, group + "/contacts/built_at", flat(c.built_at));
  put(out, group + "/contacts/builds", {static_cast<double>(c.builds)});
  put(out, group + "/clock", {static_cast<double>(k.step), k.start_time, static_cast<double>(k.removed), k.removed_mass});
}

template <int D>
DemState<D> read_dem_state(const InputFile& in, const std::string& group) {
  constexpr std::size_t kSpin = D == 2 ? 1 : 3;
  const auto read = [&](const std::string& name) {
    std::vector<double> v = get(in, group + "/" + name);
    require_finite(v, group, name);
    return v;
  };
  const std::vector<double> radius = read("grains/radius");
  const std::size_t n = radius.size();
  const std::vector<double> position = read("grains/position"), velocity = read("grains/velocity"), force = read("grains/force"),
                            omega = read("grains/omega"), torque = read("grains/torque"), inv_mass = read("grains/inv_mass"),
                            inv_inertia = read("grains/inv_inertia"), id = read("grains/id"), anchor = read("grains/anchor"),
                            prescribed = read("grains/prescribed");
  for (const auto& [name, v, width] : {std::tuple{"grains/position", &position, std::size_t(D)}, {"grains/velocity", &velocity, D},
                                       {"grains/force", &force, D}, {"grains/omega", &omega, kSpin}, {"grains/torque", &torque, kSpin},
                                       {"grains/inv_mass", &inv_mass, 1}, {"grains/inv_inertia", &inv_inertia, 1}, {"grains/id", &id, 1}})
    require_size(*v, n * width, group, name);
  require_size(prescribed, 1, group, "grains/prescribed");
  require_whole(prescribed, 0, double(n), group, "grains/prescribed");
  const auto base = static_cast<std::size_t>(prescribed[0]);
  require_size(anchor, base * D, group, "grains/anchor");
  for (std::size_t k = 0; k < n; ++k) {
    if (!(radius[k] > 0 && radius[k] <= 0.5 * (1 + 1e-12))) // the largest grain is d = 1
      damaged(group, "grains/radius[" + std::to_string(k) + "] = " + num(radius[k]) + " is not in (0, 0.5] d");
    const bool free = k >= base;
    if (free ? !(inv_mass[k] > 0 && inv_inertia[k] > 0) : !(inv_mass[k] == 0 && inv_inertia[k] == 0))
      damaged(group, "grain " + std::to_string(k) + (free ? " (free) needs inv_mass, inv_inertia > 0" : " (base) needs inv_mass = inv_inertia = 0"));
  }
  require_whole(id, 0, 9e15, group, "grains/id");

  const std::vector<double> first = read("contacts/first"), partner = read("contacts/partner"), history = read("contacts/history"),
                            built_at = read("contacts/built_at"), builds = read("contacts/builds"), clock = read("clock");
  require_size(first, n + 1, group, "contacts/first");
  require_whole(first, 0, double(partner.size()), group, "contacts/first");
  if (first.front() != 0 || first.back() != double(partner.size())) damaged(group, "contacts/first does not span contacts/partner");
  require_whole(partner, 0, n ? double(n - 1) : 0.0, group, "contacts/partner");
  for (std::size_t i = 0; i < n; ++i) {
    if (first[i + 1] < first[i]) damaged(group, "contacts/first decreases at grain " + std::to_string(i));
    for (auto a = static_cast<std::size_t>(first[i]); a < static_cast<std::size_t>(first[i + 1]); ++a)
      if (!(partner[a] > double(i)))  // a half list: partners j > i
        damaged(group, "contacts/partner[" + std::to_string(a) + "] = " + num(partner[a]) + " of grain " +
                           std::to_string(i) + " is not a later grain");
  }
  require_size(history, partner.size() * D, group, "contacts/history");
  require_size(built_at, n * D, group, "contacts/built_at");
  require_size(builds, 1, group, "contacts/builds");
  require_whole(builds, 0, 9e15, group, "contacts/builds");
  require_size(clock, 4, group, "clock");
  require_whole({clock[0], clock[2]}, 0, 9e15, group, "clock (step, removed)");

  DemState<D> s;
  Grains<D>& g = s.grains;
  unflat(position, g.position);
  unflat(velocity, g.velocity);
  unflat(force, g.force);
  unflat(omega, g.omega);
  unflat(torque, g.torque);
  g.radius = radius;
  g.inv_mass = inv_mass;
  g.inv_inertia = inv_inertia;
  from_doubles(id, g.id);
  unflat(anchor, g.anchor);
  g.prescribed = base;
  ContactList<D>& c = s.contacts;
  from_doubles(first, c.first);
  from_doubles(partner, c.partner);
  unflat(history, c.history);
  unflat(built_at, c.built_at);
  c.builds = static_cast<std::int64_t>(builds[0]);
  c.mark_touching();
  s.clock = DemClock{static_cast<std::int64_t>(clock[0]), clock[1], static_cast<std::int64_t>(clock[2]), clock[3]};
  return s;
}

void write_study_state(OutputFile& out, const StudyState& state) {
  std::string names;
  for (const auto& [name, values] : state.numbers) {
    put(out, "/study/numbers/" + name, values);
    names += name + "\n";
  }
  out.set_attribute("/study", "numbers", names);
  std::string text_names;
  for (const auto& [name, text] : state.texts) {
    out.set_attribute("/study/texts", name, text);
    text_names += name + "\n";
  }
  out.set_attribute("/study", "texts", text_names);
}

StudyState read_study_state(const InputFile& in) {
  StudyState s;
  std::istringstream numbers(in.string_attribute("/study", "numbers"));
  for (std::string name; std::getline(numbers, name);)
    if (!name.empty()) s.numbers[name] = in.read_reals("/study/numbers/" + name);
  std::istringstream texts(in.string_attribute("/study", "texts"));
  for (std::string name; std::getline(texts, name);)
    if (!name.empty()) s.texts[name] = in.string_attribute("/study/texts", name);
  return s;
}

template void write_dem_state<2>(OutputFile&, const std::string&, const DemSimulation<2>&);
template void write_dem_state<3>(OutputFile&, const std::string&, const DemSimulation<3>&);
template DemState<2> read_dem_state<2>(const InputFile&, const std::string&);
template DemState<3> read_dem_state<3>(const InputFile&, const std::string&);

}  // namespace vibroheap::dem
