#include "vibroheap/dem/lammps_dump.hpp"

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "vibroheap/core/error.hpp"

namespace vibroheap::dem {

DumpSnapshot read_lammps_dump(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCategory::kIo, "cannot read LAMMPS dump '" + path.string() + "'");
  DumpSnapshot last, current;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    throw_located(Location{path.string(), line_no, 1}, what,
                  {"expected a LAMMPS `dump custom` text file with columns id type x y [z] radius [vx vy [vz]]"},
                  ErrorCategory::kIo);
  };
  std::size_t expected = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      if (!std::getline(in, line)) fail("file ends after ITEM: TIMESTEP");
      ++line_no;
      current = DumpSnapshot{};
      current.timestep = std::stoll(line);
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      if (!std::getline(in, line)) fail("file ends after ITEM: NUMBER OF ATOMS");
      ++line_no;
      expected = std::stoull(line);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream header(line.substr(11));
      std::map<std::string, int> column;
      std::string name;
      int count = 0;
      while (header >> name) column[name] = count++;
      for (const char* required : {"id", "type", "x", "y", "radius"})
        if (!column.count(required)) fail(std::string("the ATOMS line has no '") + required + "' column");
      current.dimension = column.count("z") ? 3 : 2;
      const bool has_v = column.count("vx") && column.count("vy");
      std::vector<double> row(static_cast<std::size_t>(count));
      for (std::size_t a = 0; a < expected; ++a) {
        if (!std::getline(in, line)) fail("file ends inside the ATOMS block");
        ++line_no;
        std::istringstream fields(line);
        for (auto& v : row)
          if (!(fields >> v)) fail("an atom line has fewer than " + std::to_string(count) + " numbers");
        current.id.push_back(static_cast<std::int64_t>(row[column["id"]]));
        current.type.push_back(static_cast<int>(row[column["type"]]));
        current.position.push_back({row[column["x"]], row[column["y"]], current.dimension == 3 ? row[column["z"]] : 0.0});
        current.velocity.push_back({has_v ? row[column["vx"]] : 0.0, has_v ? row[column["vy"]] : 0.0,
                                    column.count("vz") ? row[column["vz"]] : 0.0});
        current.radius.push_back(row[column["radius"]]);
      }
      last = std::move(current);
    }
  }
  if (last.id.empty()) fail("no ITEM: ATOMS block found");
  return last;
}

template <int D>
void add_free_grains(const DumpSnapshot& s, Grains<D>& grains) {
  if (s.dimension != D)
    throw Error(ErrorCategory::kUsage, "the dump is " + std::to_string(s.dimension) + "D, the run is " + std::to_string(D) + "D");
  for (std::size_t k = 0; k < s.id.size(); ++k) {
    Vec<D> x, v;
    for (int a = 0; a < D; ++a) {
      x[a] = s.position[k][a];
      v[a] = s.velocity[k][a];
    }
    grains.add_free(x, s.radius[k], v, s.id[k]);
  }
}

template void add_free_grains<2>(const DumpSnapshot&, Grains<2>&);
template void add_free_grains<3>(const DumpSnapshot&, Grains<3>&);

}  // namespace vibroheap::dem
