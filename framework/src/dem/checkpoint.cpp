#include "vibroheap/dem/checkpoint.hpp"

#include <sstream>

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

void put(OutputFile& out, const std::string& path, const std::vector<double>& data) {
  out.write(path, std::span<const double>(data), "1");
}
std::vector<double> get(const InputFile& in, const std::string& path) {
  if (!in.exists(path)) throw Error(ErrorCategory::kIo, "checkpoint has no dataset " + path);
  return in.read_reals(path);
}

}  // namespace

double StudyState::number(const std::string& name) const {
  auto it = numbers.find(name);
  if (it == numbers.end() || it->second.empty()) throw Error(ErrorCategory::kIo, "checkpoint has no study value '" + name + "'");
  return it->second[0];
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
  DemState<D> s;
  Grains<D>& g = s.grains;
  unflat(get(in, group + "/grains/position"), g.position);
  unflat(get(in, group + "/grains/velocity"), g.velocity);
  unflat(get(in, group + "/grains/force"), g.force);
  unflat(get(in, group + "/grains/omega"), g.omega);
  unflat(get(in, group + "/grains/torque"), g.torque);
  g.radius = get(in, group + "/grains/radius");
  g.inv_mass = get(in, group + "/grains/inv_mass");
  g.inv_inertia = get(in, group + "/grains/inv_inertia");
  from_doubles(get(in, group + "/grains/id"), g.id);
  unflat(get(in, group + "/grains/anchor"), g.anchor);
  g.prescribed = static_cast<std::size_t>(get(in, group + "/grains/prescribed").at(0));
  ContactList<D>& c = s.contacts;
  from_doubles(get(in, group + "/contacts/first"), c.first);
  from_doubles(get(in, group + "/contacts/partner"), c.partner);
  unflat(get(in, group + "/contacts/history"), c.history);
  unflat(get(in, group + "/contacts/built_at"), c.built_at);
  c.builds = static_cast<std::int64_t>(get(in, group + "/contacts/builds").at(0));
  c.mark_touching();
  const std::vector<double> clock = get(in, group + "/clock");
  s.clock = DemClock{static_cast<std::int64_t>(clock.at(0)), clock.at(1), static_cast<std::int64_t>(clock.at(2)), clock.at(3)};
  const std::size_t n = g.radius.size();
  if (g.position.size() != n || g.velocity.size() != n || g.omega.size() != n || c.first.size() != n + 1 ||
      c.history.size() != c.partner.size())
    throw Error(ErrorCategory::kIo, "checkpoint group " + group + " is inconsistent (array sizes differ)");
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
