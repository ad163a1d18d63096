// LAMMPS as vibroheap's scale-out engine (docs/lammps.md): the deck and data file of the dem_heap
// study's physics, running LAMMPS, and reading its dumps and tables back.
#include "vibroheap/dem/lammps.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <map>
#include <sstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/version.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/io/paths.hpp"

namespace vibroheap {

std::string lammps_number(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

std::string lammps_ramp(double ramp_time) {
  if (!(ramp_time > 0)) return "(v_t>=0)";
  const std::string T = lammps_number(ramp_time);
  return "((v_t>=0)+(v_t<0)*(v_t>-" + T + ")*(v_t+" + T + ")/" + T + ")";
}

std::string lammps_ramp_rate(double ramp_time) {
  if (!(ramp_time > 0)) return "0";
  const std::string T = lammps_number(ramp_time);
  return "((v_t<0)*(v_t>-" + T + ")/" + T + ")";
}

}  // namespace vibroheap

namespace vibroheap::dem {

namespace {

std::string num(double x) { return lammps_number(x); }

}  // namespace

std::string lammps_comment_text(const std::string& text) {
  // LAMMPS reads a deck line by line: a newline would end the comment and start a command
  // (`shell ...`), a trailing '&' would join the next line to it, '$' substitutes variables and
  // quotes change what '#' means. A study's path comes from whoever sent the study, so only
  // printable ASCII other than these reaches the deck or the data file's title line.
  std::string safe;
  safe.reserve(text.size());
  for (const unsigned char c : text) safe += (c >= 0x20 && c < 0x7f && c != '&' && c != '$' && c != '"' && c != '\'' && c != '\\') ? char(c) : '?';
  return safe;
}

namespace {
std::string drive_fix(int dimension) {
  return std::string("fix            drive base move variable ") +
         (dimension == 2 ? "v_zero v_dz NULL v_zero v_vz NULL" : "v_zero v_zero v_dz v_zero v_zero v_vz") + "\n";
}
std::string drive_variables(const LammpsMotion& motion, double start, double dt, const DemUnits& units) {
  std::ostringstream o;
  o << "variable       t equal " << num(start) << "+step*" << num(dt) << "*" << num(units.time())
    << "   # the excitation's time [s]; 0 is the end of the ramp\n"
    << "variable       dz equal (" << motion.position << ")/" << num(units.length) << "   # z(t) [d]\n"
    << "variable       vz equal (" << motion.velocity << ")/" << num(units.velocity()) << "   # dz/dt [sqrt(g d)]\n"
    << "variable       zero equal 0\n";
  return o.str();
}
}  // namespace

std::string lammps_drive_lines(const LammpsMotion& motion, int dimension, double start, double dt, const DemUnits& units) {
  return drive_variables(motion, start, dt, units) + drive_fix(dimension);
}

std::string lammps_deck_text(const LammpsDeck& k) {
  const bool two = k.dimension == 2;
  const char* up = two ? "y" : "z";
  const std::string tu = num(k.units.time());
  const std::int64_t settle_steps = static_cast<std::int64_t>(std::ceil(k.settle_time / k.settle_dt));
  const std::int64_t settle_chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(1.0 / k.settle_dt)));
  const std::int64_t thermo = std::max<std::int64_t>(k.steps_per_period, k.vibration_steps / 1000 / k.steps_per_period * k.steps_per_period);
  std::ostringstream o;
  o << "# vibroheap " << kVersion << " (" << kGitSha << "): the dem_heap study " << lammps_comment_text(k.study_path) << " (thesis §4.2, " << k.dimension
    << "D) as a LAMMPS deck.\n"
    << "# Units lj: the largest grain's diameter d = " << k.units.length * 1e3 << " mm (grain_diameter), its mass m = "
    << k.units.mass * 1e6 << " mg (grain_mass)\n"
    << "# and g = " << k.units.gravity << " m/s^2 are 1; the time unit sqrt(d/g) is " << tu << " s.\n"
    << "#   lmp -in " << LammpsFiles::kDeck << "                   one process\n"
    << "#   mpirun -np 64 lmp -in " << LammpsFiles::kDeck << "     MPI (srun lmp -in " << LammpsFiles::kDeck << " under SLURM)\n"
    << "#   ... -var resume 1 -var restart_file vibrate.a.restart -var phase vibrate -var session 1      continue from a restart\n"
    << "# `vibroheap run STUDY --engine lammps` writes, runs and imports it; `vibroheap resume DIR` continues it.\n"
    << "# Touching the file '" << LammpsFiles::kStop << "' here halts the run within 100 steps and writes a restart.\n"
    << "variable resume index 0            # 1: continue from restart_file\n"
    << "variable restart_file index none\n"
    << "variable phase index " << (k.settle ? "settle" : "vibrate") << "       # the phase a restart file holds\n"
    << "variable session index 0          # numbers the output files of each (re)start\n\n"
    << "units          lj\n"
    << "atom_style     sphere\n"
    << "dimension      " << k.dimension << "\n"
    << "boundary       " << (two ? "m m p" : "m m m") << "   # shrink-wrapped: grains leave only through the outflow\n"
    << "newton         off                 # before read_restart, which does not restore it\n"
    << "comm_modify    vel yes             # pair granular needs the velocities of ghost grains\n"
    << "if \"${resume} == 0\" then \"read_data " << LammpsFiles::kData << "\" else \"read_restart ${restart_file}\"\n"
    << "group          base type 2         # the base: grains of d = 1 " << (two ? "touching on y = 0 over -R..R" : "on the unit grid inside R at z = 0")
    << ", R = " << k.radius << " d (radius)\n"
    << "group          flow type 1         # free grains, diameters uniform in [min_diameter, 1] d\n"
    << "# constant density with m = 1 for d = 1: m = D^" << (two ? "2 (disks)" : "3 (spheres)") << "\n"
    << "if \"${resume} == 0\" then \"set group all " << (two ? "density/disc " : "density ") << num(two ? 4 / M_PI : 6 / M_PI) << "\"\n"
    << "pair_style     granular            # re-issued after read_restart, which loses its cutoff\n"
    << "pair_coeff     * * " << k.pair_coeff << "\n"
    << "# contact = " << lammps_comment_text(k.contact_name) << " (thesis (4.1)-(4.7) for linear_spring_dashpot; docs/lammps.md has the mapping)\n"
    << "neighbor       0.3 bin             # Verlet skin 0.3 d, as vibroheap's engine\n"
    << "neigh_modify   delay 0 every 1 check yes\n"
    << "fix            integ flow nve/sphere" << (two ? " disc          # velocity Verlet; disks: I = m r^2/2" : "               # velocity Verlet; spheres: I = 2 m r^2/5")
    << "\n"
    << "fix            gravity flow gravity 1.0 vector 0 " << (two ? "-1 0" : "0 -1") << "\n"
    << (two ? "fix            plane all enforce2d\n" : "")
    << "region         sink block INF INF " << (two ? "INF " + num(-k.outflow_depth) + " INF INF" : "INF INF INF " + num(-k.outflow_depth))
    << " units box\n"
    << "fix            outflow flow evaporate 100 1000000000 sink 4711   # grains " << k.outflow_depth
    << " d below the base leave over the edge (checked every 100 steps)\n"
    << "compute        ke flow ke\n"
    << "compute        spin flow erotate/sphere\n"
    << "compute        base_force base reduce sum f" << up << "   # the grains' force on the base, vertical [m g]\n"
    << "variable       grains equal count(flow)\n"
    << "variable       energy equal c_ke+c_spin\n"
    << "variable       mass equal mass(flow)\n"
    << "variable       potential equal mass(flow)*xcm(flow," << up << ")   # U_g (5.4) [m g d]\n"
    << "compute_modify thermo_temp dynamic/dof yes\n"
    << "thermo_style   custom step time atoms v_energy c_base_force cpu\n"
    << "thermo_modify  lost ignore norm no flush yes   # after thermo_style, which resets it\n"
    << "variable       stop equal is_file(" << LammpsFiles::kStop << ")\n"
    << "fix            stop all halt 100 v_stop > 0.5 error continue\n"
    << "if \"${phase} == vibrate\" then \"jump SELF vibrate\"\n\n";
  o << "# ---------------------------------------------------------------- settling (§4.2)\n"
    << "# dt = t_col/settle_resolution; until the kinetic energy per grain is below settle_energy = " << num(k.settle_energy)
    << " m g d,\n# after at least 10 sqrt(d/g), at most settle_time = " << num(k.settle_time) << " sqrt(d/g)\n"
    << "print          \"vibroheap phase settle " << settle_steps << "\"\n"
    << "timestep       " << num(k.settle_dt) << "\n"
    << "variable       energy_per_grain equal v_energy/(v_grains+(v_grains==0))\n"
    << "variable       settled equal (v_energy_per_grain<" << num(k.settle_energy) << ")*(time>10)\n"
    << "fix            settled all halt " << settle_chunk << " v_settled > 0.5 error continue\n"
    << "restart        " << std::max<std::int64_t>(settle_chunk, settle_steps / 10) << " settle.a.restart settle.b.restart\n"
    << "thermo         " << settle_chunk << "\n"
    << "run            " << settle_steps << " upto\n"
    << "unfix          settled\n"
    << "if \"${stop} > 0.5\" then \"write_restart settle.restart\" \"quit 0\"\n"
    << "# the settled heap: time, kinetic energy per grain, grains, base force, their mass, U_g\n"
    << "print          \"$(time:%.17g) $(v_energy_per_grain:%.17g) $(v_grains) $(c_base_force:%.17g) $(v_mass:%.17g) $(v_potential:%.17g)\" file settled.txt\n"
    << "write_dump     all custom settled.dump id type x y" << (two ? "" : " z") << " radius vx vy" << (two ? "" : " vz")
    << " modify format float %.17g\n"
    << "restart        0\n"
    << "reset_timestep 0                   # vibration starts at step 0 (fix move must come after this)\n"
    << "label          vibrate\n\n";
  // The base_force measurement's samples (fig 6.5); with no such measurement the file is still
  // written at its default rate (it costs LAMMPS nothing that matters).
  const std::int64_t base_samples = k.base_samples_per_period > 0 ? k.base_samples_per_period : 32;
  const std::int64_t base_every = std::max<std::int64_t>(1, k.steps_per_period / base_samples);
  o << "# ---------------------------------------------------------------- vibration (§4.2, §5.2)\n"
    << "# excitation = " << lammps_comment_text(k.excitation_name) << "; dt = " << num(k.vibration_dt) << " sqrt(d/g): " << k.steps_per_period
    << " steps per period, <= t_col/vibration_resolution\n"
    << "print          \"vibroheap phase vibrate " << k.vibration_steps << "\"\n"
    << "timestep       " << num(k.vibration_dt) << "\n"
    << drive_variables(k.motion, k.excitation_start, k.vibration_dt, k.units)
    << "variable       power equal -c_base_force*v_vz          # W'_vib (5.2): the power the base gives the grains\n"
    << "fix            period_means all ave/time 1 " << k.steps_per_period << " " << k.steps_per_period
    << " c_base_force v_power file period_means.${session}.txt format \" %.17g\"   # means over each period\n"
    << "fix            period_ends all ave/time " << k.steps_per_period << " 1 " << k.steps_per_period
    << " v_potential v_energy v_grains v_mass file period_ends.${session}.txt format \" %.17g\"\n"
    << "fix            base_samples all ave/time " << base_every << " 1 " << base_every
    << " c_base_force file base_force.${session}.txt format \" %.17g\"   # " << base_samples << " a period (fig 6.5)\n"
    << "dump           profiles all custom " << k.profile_steps << " profiles.${session}.dump id type x y" << (two ? "" : " z")
    << " radius vx vy" << (two ? "" : " vz") << "   # every profile_interval: h(r, t) (4.12), depth profiles\n"
    << "dump_modify    profiles format float %.10g\n"
    << "dump           snapshots flow custom " << k.snapshot_steps << " snapshots.${session}.dump id type x y" << (two ? "" : " z")
    << " radius vx vy" << (two ? " omegaz" : " vz omegax omegay omegaz") << "   # every snapshot_interval\n"
    << "dump_modify    snapshots format float %.17g\n"
    << "restart        " << k.restart_steps << " vibrate.a.restart vibrate.b.restart\n"
    << "thermo         " << thermo << "\n";
  // A sinusoid after a ramp of whole steps: the formula drives the ramp, `fix move wiggle` the rest.
  const double tau = k.units.time();
  const auto ramp_steps = static_cast<std::int64_t>(std::llround(-k.excitation_start / (k.vibration_dt * tau)));
  const bool wiggle = k.motion.wiggle_amplitude > 0 && k.excitation_start < 0 && ramp_steps < k.vibration_steps &&
                      std::fabs(double(ramp_steps) * k.vibration_dt * tau + k.excitation_start) < 1e-9 * -k.excitation_start;
  if (wiggle) {
    const double w = 2 * M_PI / k.motion.wiggle_period, a = k.motion.wiggle_amplitude;
    o << "if \"$(step) >= " << ramp_steps << "\" then \"jump SELF steady\"   # a restart after the ramp\n"
      << drive_fix(k.dimension) << "run            " << ramp_steps << " upto   # the ramp (excitation.ramp_time)\n"
      << "unfix          drive\n"
      << "if \"${stop} > 0.5\" then \"write_restart vibrate.restart\" \"quit 0\"\n"
      << "label          steady\n"
      << "# after the ramp z = A sin(2 pi f t) exactly: LAMMPS's compiled wiggle, phase 0 at the handover\n"
      << "variable       vz delete\n"
      << "variable       vz equal " << num(a * w / k.units.velocity()) << "*cos(" << num(w) << "*v_t)   # dz/dt [sqrt(g d)]\n"
      << "fix            drive_steady base move wiggle " << (two ? "0 " + num(a / k.units.length) + " NULL " : "0 0 " + num(a / k.units.length) + " ")
      << num(k.motion.wiggle_period / tau) << "\n";
  } else {
    o << drive_fix(k.dimension);
  }
  o << "run            " << k.vibration_steps << " upto\n"
    << "if \"${stop} > 0.5\" then \"write_restart vibrate.restart\" \"quit 0\"\n"
    << "print          \"vibroheap done\"\n";
  return o.str();
}

template <int D>
void write_lammps_data(const std::filesystem::path& path, const Grains<D>& g, const LammpsDeck& k) {
  std::ostringstream o;
  o << "vibroheap " << kVersion << ": " << g.size() << " grains of " << lammps_comment_text(k.study_path) << ", lengths in d\n\n"
    << g.size() << " atoms\n2 atom types\n\n";
  double lo[3] = {-1, -1, -0.5}, hi[3] = {1, 1, 0.5};
  for (std::size_t i = 0; i < g.size(); ++i)
    for (int a = 0; a < D; ++a) {
      lo[a] = std::min(lo[a], g.position[i][a] - 1);
      hi[a] = std::max(hi[a], g.position[i][a] + 1);
    }
  lo[D - 1] = std::min(lo[D - 1], -k.outflow_depth - 1);
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) o << num(lo[a]) << " " << num(hi[a]) << " " << names[a] << "lo " << names[a] << "hi\n";
  o << "\nAtoms # sphere\n\n";
  for (std::size_t i = 0; i < g.size(); ++i) {
    o << g.id[i] + 1 << " " << (i < g.prescribed ? 2 : 1) << " " << num(2 * g.radius[i]) << " 1";
    for (int a = 0; a < 3; ++a) o << " " << num(a < D ? g.position[i][a] : 0.0);
    o << "\n";
  }
  write_file_atomically(path, o.str());
}
template void write_lammps_data<2>(const std::filesystem::path&, const Grains<2>&, const LammpsDeck&);
template void write_lammps_data<3>(const std::filesystem::path&, const Grains<3>&, const LammpsDeck&);

std::string lammps_executable() {
  if (const char* own = std::getenv("VIBROHEAP_LMP"); own && *own) {
    if (access(own, X_OK) == 0) return std::filesystem::absolute(own).string();  // LAMMPS runs in DIR/lammps
    throw Error(ErrorCategory::kUsage, std::string("VIBROHEAP_LMP=") + own + " is not an executable LAMMPS; unset it to use `lmp` from PATH");
  }
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && access((dir + "/lmp").c_str(), X_OK) == 0) return dir + "/lmp";
  throw Error(ErrorCategory::kUsage,
              "the LAMMPS engine needs `lmp`, which is not on PATH\n"
              "  install it: apt-get install lammps openmpi-bin (Debian; bash scripts/setup.sh does this), or build LAMMPS\n"
              "  with the GRANULAR package and set VIBROHEAP_LMP=/path/to/lmp");
}

namespace {

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

bool numeric_row(const std::string& line, std::vector<double>& values) {
  values.clear();
  const char* p = line.c_str();
  while (*p) {
    while (*p == ' ' || *p == '\t') ++p;
    if (!*p || *p == '\n' || *p == '\r') break;
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p) return false;
    values.push_back(v);
    p = end;
  }
  return !values.empty();
}

}  // namespace

LammpsRunReport run_lammps(const std::filesystem::path& dir, const std::string& deck, const std::string& log,
                           const LammpsLaunch& launch, const std::vector<std::pair<std::string, std::string>>& variables,
                           Progress& progress) {
  std::vector<std::string> argv = split_words(launch.launcher);
  if (!argv.empty()) {
    const std::string tool = std::filesystem::path(argv[0]).filename().string();
    if (tool == "mpirun" || tool == "mpiexec") {
      if (geteuid() == 0) argv.push_back("--allow-run-as-root");
      argv.insert(argv.end(), {"-np", std::to_string(launch.ranks)});
    } else if (tool == "srun" && launch.ranks > 1) {
      argv.insert(argv.end(), {"-n", std::to_string(launch.ranks)});
    }
  } else if (launch.ranks > 1) {
    argv = {"mpirun"};
    if (geteuid() == 0) argv.push_back("--allow-run-as-root");
    argv.insert(argv.end(), {"-np", std::to_string(launch.ranks)});
  }
  argv.insert(argv.end(), {lammps_executable(), "-in", deck, "-log", log, "-nocite"});
  for (const auto& [name, value] : variables) argv.insert(argv.end(), {"-var", name, value});
  std::string command;
  for (const auto& a : argv) command += (command.empty() ? "" : " ") + a;

  const std::filesystem::path stop = dir / LammpsFiles::kStop;
  std::error_code ec;
  std::filesystem::remove(stop, ec);
  int pipe_fd[2];
  if (pipe(pipe_fd) != 0) throw Error(ErrorCategory::kIo, "cannot start LAMMPS: " + std::string(std::strerror(errno)));
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) throw Error(ErrorCategory::kIo, "cannot start LAMMPS: " + std::string(std::strerror(errno)));
  if (child == 0) {
    // Its own process group, so a terminal's Ctrl-C reaches vibroheap only (which asks LAMMPS to
    // halt with a restart); and it dies with vibroheap.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    dup2(pipe_fd[1], 1);
    dup2(pipe_fd[1], 2);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    if (chdir(dir.c_str()) != 0) _exit(127);
    setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 0);
    setenv("OMP_NUM_THREADS", "1", 1);
    std::vector<char*> args;
    for (auto& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::fprintf(stderr, "cannot run %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  close(pipe_fd[1]);
  LammpsRunReport report{command, ""};
  std::string pending, error, last_command, tail;
  std::vector<double> row;
  bool stop_written = false, started = false;
  double phase_steps = 0;
  auto handle_line = [&](const std::string& line) {
    tail += line + "\n";  // the last 4000 characters, shown when LAMMPS dies without an ERROR line
    if (tail.size() > 4000) tail.erase(0, tail.size() - 4000);
    if (line.rfind("LAMMPS (", 0) == 0) report.version = line.substr(8, line.find(')') - 8);
    if (line.rfind("ERROR", 0) == 0 && error.empty()) error = line;
    if (line.rfind("Last command:", 0) == 0) last_command = line.substr(13);
    // LAMMPS echoes the deck's `print` lines; anything else that looks like one (a line a dump or
    // a user's LAMMPS writes) is only output.
    const auto words = split_words(line);
    char* end = nullptr;
    const double steps = words.size() == 4 ? std::strtod(words[3].c_str(), &end) : 0.0;
    if (words.size() == 4 && words[0] == "vibroheap" && words[1] == "phase" && (words[2] == "settle" || words[2] == "vibrate") &&
        end && *end == '\0' && steps >= 0 && steps < 1e18) {
      if (started) progress.finish();
      phase_steps = std::max(1.0, steps);
      progress.start(std::string(words[2] == "settle" ? "LAMMPS: settling the heap" : "LAMMPS: vibrating") + " (" +
                         std::to_string(launch.ranks) + (launch.ranks == 1 ? " rank)" : " ranks)"),
                     phase_steps);
      started = true;
    } else if (started && numeric_row(line, row) && row.size() >= 6 && !interrupt_requested() && row[0] >= 0 && row[0] < 1e18 &&
               row[2] >= 0 && row[2] < 1e18) {
      progress.update(row[0], static_cast<std::uint64_t>(row[0]), static_cast<std::uint64_t>(row[2]));
    }
  };
  char buffer[65536];
  for (;;) {
    if (interrupt_requested() && !stop_written) {
      std::ofstream(stop) << "vibroheap asks LAMMPS to halt and write a restart\n";
      stop_written = true;
    }
    pollfd p{pipe_fd[0], POLLIN, 0};
    const int ready = poll(&p, 1, 200);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t n = read(pipe_fd[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t end; (end = pending.find('\n')) != std::string::npos;) {
      handle_line(pending.substr(0, end));
      pending.erase(0, end + 1);
    }
  }
  if (!pending.empty()) handle_line(pending);
  close(pipe_fd[0]);
  int status = 0;
  while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  if (started) progress.finish();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  if (!error.empty())
    throw Error(ErrorCategory::kRuntime, "LAMMPS stopped: " + error + (last_command.empty() ? "" : "\n  deck line:" + last_command) +
                                             "\n  deck: " + (dir / deck).string() + "\n  command: " + command);
  if (code != 0)
    throw Error(ErrorCategory::kRuntime, "LAMMPS exited with status " + std::to_string(code) + "\n  command: " + command +
                                             "\n  its last output:\n" + tail);
  if (stop_written || interrupt_requested()) throw Error(interrupt_category(), "LAMMPS halted and wrote a restart in " + dir.string());
  return report;
}

namespace {

// The longest line a dump or table may have: an atom row is a few hundred bytes; a file with no
// newline in its first megabytes is not a LAMMPS text file.
constexpr std::size_t kLongestLine = 1 << 20;

// One check of every grain read from a dump, for `initial_state` and `import lammps` alike:
// finite numbers, a whole id and type, 0 < r <= d/2 (d, the unit of length, is the largest
// grain's diameter) and coordinates within 10^6 d of the origin.
template <class Fail>
void check_dump_atom(const std::vector<double>& row, double radius, double id, double type, std::initializer_list<double> motion,
                     const Fail& fail) {
  for (std::size_t k = 0; k < row.size(); ++k)
    if (!std::isfinite(row[k])) fail("column " + std::to_string(k + 1) + " of an atom line is " + lammps_number(row[k]) + ", not a finite number");
  if (!(radius > 0 && radius <= 0.5 * (1 + 1e-9)))
    fail("a grain of radius " + lammps_number(radius) + " d: grains must have 0 < r <= 1/2 d (the unit of length d is the largest "
         "grain's diameter: --grain-diameter, or the study's grain_diameter)");
  if (!(id >= 0 && id < 9e15 && id == std::floor(id))) fail("an atom id " + lammps_number(id) + " is not a whole number >= 0");
  if (!(type >= 0 && type < 1e9 && type == std::floor(type))) fail("an atom type " + lammps_number(type) + " is not a whole number >= 0");
  for (const double x : motion)
    if (std::fabs(x) > 1e6) fail("a coordinate or velocity of " + lammps_number(x) + " d (or sqrt(g d)): beyond 10^6, not a heap's");
}

}  // namespace

void read_lammps_dump_frames(const std::vector<std::filesystem::path>& files, const std::function<void(const DumpFrame&)>& frame) {
  // Read in passes and to the end: a FIFO or a device would block or never end.
  for (const auto& file : files) require_regular_file(file, "LAMMPS dump");
  // Steps of every file first, so a repeated step is read from the last file that has it.
  std::map<std::int64_t, std::size_t> owner;
  std::vector<std::map<std::int64_t, bool>> steps(files.size());
  // One file owns all its frames: the first pass, which finds the owners, is only needed for several.
  for (int pass = files.size() > 1 ? 0 : 1; pass < 2; ++pass) {
    if (pass == 1) {
      for (std::size_t f = 0; f < files.size(); ++f)
        for (const auto& [s, seen] : steps[f]) owner[s] = f;
    }
    for (std::size_t f = 0; f < files.size(); ++f) {
      const std::string name = files[f].string();
      gzFile in = gzopen(name.c_str(), "rb");
      if (!in) throw Error(ErrorCategory::kIo, "cannot read LAMMPS dump '" + name + "': " + std::strerror(errno));
      std::string line;
      int line_no = 0;
      char buf[8192];
      // `fail` is defined below; a line too long is told through it.
      bool too_long = false;
      auto next = [&]() {
        line.clear();
        for (;;) {
          if (!gzgets(in, buf, sizeof buf)) return !line.empty();
          line += buf;
          if (line.size() > kLongestLine) {
            too_long = true;
            return false;
          }
          if (!line.empty() && line.back() == '\n') {
            line.pop_back();
            ++line_no;
            return true;
          }
        }
      };
      auto fail = [&](const std::string& what) {
        gzclose(in);
        throw_located(Location{name, line_no, 1}, what,
                      {"expected a LAMMPS `dump custom` text file (gzipped or not) with columns id type x y [z] radius [vx vy [vz]] [omegaz]"},
                      ErrorCategory::kIo);
      };
      DumpFrame current;
      std::size_t frames_seen = 0;
      double time = std::nan("");  // ITEM: TIME comes before ITEM: TIMESTEP
      std::size_t expected = 0;
      std::vector<double> row;
      while (next()) {
        if (line_no % 4096 == 0) throw_if_interrupted("reading " + name);
        if (line.rfind("ITEM: TIME", 0) == 0 && line.rfind("ITEM: TIMESTEP", 0) != 0) {
          if (!next()) fail("file ends after ITEM: TIME");
          char* end = nullptr;
          time = std::strtod(line.c_str(), &end);
          if (end == line.c_str() || !std::isfinite(time)) fail("ITEM: TIME is not a finite number: '" + line.substr(0, 80) + "'");
        } else if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
          if (!next()) fail("file ends after ITEM: TIMESTEP");
          current = DumpFrame{};
          current.time = time;
          time = std::nan("");
          try {
            current.timestep = std::stoll(line);
          } catch (const std::exception&) {
            fail("the timestep is not a whole number: '" + line + "'");
          }
        } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
          if (!next()) fail("file ends after ITEM: NUMBER OF ATOMS");
          char* end = nullptr;
          const double count = std::strtod(line.c_str(), &end);
          if (end == line.c_str() || !(count >= 0 && count < 1e10)) fail("the number of atoms is not a count: '" + line + "'");
          expected = static_cast<std::size_t>(count);
        } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
          std::map<std::string, std::size_t> column;
          std::size_t count = 0;
          for (const auto& w : split_words(line.substr(11))) column[w] = count++;
          for (const char* required : {"id", "type", "x", "y", "radius"})
            if (!column.count(required)) fail(std::string("the ATOMS line has no '") + required + "' column");
          current.dimension = column.count("z") ? 3 : 2;
          current.has_velocity = column.count("vx") && column.count("vy");
          current.has_omega = column.count("omegaz") > 0;
          const bool keep = pass == 1 && (files.size() == 1 || owner.at(current.timestep) == f);
          ++frames_seen;
          auto at = [&](const char* c) { return column.count(c) ? static_cast<long>(column[c]) : -1L; };
          const long cx = at("x"), cy = at("y"), cz = at("z"), cr = at("radius"), cid = at("id"), ct = at("type");
          const long cvx = at("vx"), cvy = at("vy"), cvz = at("vz"), cwx = at("omegax"), cwy = at("omegay"), cwz = at("omegaz");
          for (std::size_t a = 0; a < expected; ++a) {
            if (!next()) fail("file ends inside the ATOMS block (" + std::to_string(a) + " of " + std::to_string(expected) + " atoms)");
            if (a % 4096 == 0) throw_if_interrupted("reading " + name);
            if (!keep) continue;
            if (!numeric_row(line, row) || row.size() < count) fail("an atom line has fewer than " + std::to_string(count) + " numbers");
            auto v = [&](long c) { return c >= 0 ? row[static_cast<std::size_t>(c)] : 0.0; };
            check_dump_atom(row, v(cr), v(cid), v(ct), {v(cx), v(cy), v(cz), v(cvx), v(cvy), v(cvz), v(cwx), v(cwy), v(cwz)},
                            [&](const std::string& why) { fail(why); });
            current.id.push_back(static_cast<std::int64_t>(v(cid)));
            current.type.push_back(static_cast<int>(v(ct)));
            current.position.push_back({v(cx), v(cy), v(cz)});
            current.velocity.push_back({v(cvx), v(cvy), v(cvz)});
            current.omega.push_back({v(cwx), v(cwy), v(cwz)});
            current.radius.push_back(v(cr));
          }
          if (pass == 0) {
            steps[f][current.timestep] = true;
          } else if (keep) {
            // A resumed session starts at its restart's step, so file by file, frame by frame is
            // step order once the frames repeated by a later file are left to it.
            frame(current);
          }
        }
      }
      if (too_long) fail("a line longer than " + std::to_string(kLongestLine) + " bytes: not a LAMMPS dump text file");
      gzclose(in);
      if (frames_seen == 0) throw Error(ErrorCategory::kIo, "LAMMPS dump '" + name + "' holds no ITEM: ATOMS block");
    }
  }
}

std::vector<std::vector<double>> read_lammps_table(const std::vector<std::filesystem::path>& files) {
  std::map<double, std::vector<double>> rows;
  std::vector<double> row;
  for (const auto& file : files) {
    require_regular_file(file, "LAMMPS output");
    std::ifstream in(file);
    if (!in) throw Error(ErrorCategory::kIo, "cannot read LAMMPS output '" + file.string() + "'");
    int number = 0;
    for (std::string line; std::getline(in, line);) {
      ++number;
      if (number % 4096 == 0) throw_if_interrupted("reading " + file.string());
      if (line.size() > kLongestLine) throw_located(Location{file.string(), number, 1}, "a line longer than 1 MiB: not a LAMMPS output table", {}, ErrorCategory::kIo);
      if (line.empty() || line[0] == '#') continue;
      if (!numeric_row(line, row)) continue;
      // The same guard as every result: a NaN or inf of LAMMPS (an unstable run) is never measured.
      for (std::size_t k = 0; k < row.size(); ++k)
        if (!std::isfinite(row[k]))
          throw_located(Location{file.string(), number, 1}, "column " + std::to_string(k + 1) + " is " + lammps_number(row[k]) +
                                                               ": LAMMPS wrote a value that is not finite (did the run go unstable?)",
                        {"see the LAMMPS log in the same directory; nothing of this run is stored as a result"}, ErrorCategory::kRuntime);
      rows[row[0]] = row;
    }
  }
  std::vector<std::vector<double>> out;
  for (auto& [step, r] : rows) out.push_back(std::move(r));
  return out;
}

}  // namespace vibroheap::dem
