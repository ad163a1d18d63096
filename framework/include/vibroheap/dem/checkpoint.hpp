#pragma once
// Checkpoints of a DEM state: everything DemSimulation needs to continue bitwise (grains with
// forces and torques, contact list with tangential histories and build positions, clock), plus
// the study's own numbers. Written atomically through OutputFile (temporary file, fsync, rename,
// fsync of the directory).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vibroheap/dem/simulation.hpp"

namespace vibroheap {
class OutputFile;
class InputFile;
}  // namespace vibroheap

namespace vibroheap::dem {

// The study's own state: named arrays of doubles and named strings.
// Reading back checks what it reads: a missing entry, a wrong count, a non-finite number or a
// value outside its range throws Error(kIo) "checkpoint ... is damaged: ..." (exit 5).
struct StudyState {
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, std::string> texts;
  double number(const std::string& name) const;
  // `count` values (0: any number of them), all finite unless `finite` is false (a quantity not yet
  // measured, kept as NaN: the settled slope while the heap still settles).
  const std::vector<double>& values(const std::string& name, std::size_t count = 0, bool finite = true) const;
  std::int64_t whole(const std::string& name, double lo, double hi) const;
  const std::string& text(const std::string& name, const std::vector<std::string>& allowed = {}) const;
};

template <int D>
void write_dem_state(OutputFile& out, const std::string& group, const DemSimulation<D>& sim);
template <int D>
struct DemState {
  Grains<D> grains;
  ContactList<D> contacts;
  DemClock clock;
};
// Validates every restored array: sizes against the grain count, finiteness, radii in (0, 1],
// positive inverse masses of free grains, the CSR contact list (monotone offsets, partners j > i
// in range), whole-number ids and counters.
template <int D>
DemState<D> read_dem_state(const InputFile& in, const std::string& group);

// Named fields of a StudyState under a prefix, one function for both directions: a part of the
// run (the driver, a measurement) lists its accumulators once, in a function that calls field()
// for each; writing a checkpoint stores them, resuming reads them back into the same variables
// (a missing one, or one of the wrong size, is a damaged checkpoint).
class NamedState {
 public:
  NamedState(StudyState& state, std::string prefix, bool restoring)
      : state_(state), prefix_(std::move(prefix)), restoring_(restoring) {}
  bool restoring() const { return restoring_; }
  void field(const std::string& name, double& value);
  void field(const std::string& name, std::int64_t& value);
  void field(const std::string& name, std::size_t& value);
  void field(const std::string& name, std::vector<double>& values);
  void field(const std::string& name, std::string& text);

 private:
  StudyState& state_;
  std::string prefix_;
  bool restoring_;
};

void write_study_state(OutputFile& out, const StudyState& state);
StudyState read_study_state(const InputFile& in);

}  // namespace vibroheap::dem
