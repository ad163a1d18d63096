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
struct StudyState {
  std::map<std::string, std::vector<double>> numbers;
  std::map<std::string, std::string> texts;
  double number(const std::string& name) const;
};

template <int D>
void write_dem_state(OutputFile& out, const std::string& group, const DemSimulation<D>& sim);
template <int D>
struct DemState {
  Grains<D> grains;
  ContactList<D> contacts;
  DemClock clock;
};
template <int D>
DemState<D> read_dem_state(const InputFile& in, const std::string& group);

void write_study_state(OutputFile& out, const StudyState& state);
StudyState read_study_state(const InputFile& in);

}  // namespace vibroheap::dem
