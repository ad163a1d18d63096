// Requirement (issue 7): a DEM heap run survives SIGKILL and SIGINT — `vibroheap resume` continues
// from the last checkpoint to a result bitwise equal to the uninterrupted run, with no frame
// written twice, and every HDF5 file left behind opens with h5dump; the generated XDMF references
// only datasets that exist with the stated shapes; the reduced 2D heap's key numbers are sane.
#include <signal.h>

#include <chrono>
#include <fstream>
#include <cstring>
#include <random>
#include <sstream>
#include <thread>

#include "cli_fixture.hpp"
#include "vibroheap/io/output_file.hpp"

namespace {

using vibroheap::testing::Cli;
using vibroheap::testing::Result;
using vibroheap::testing::kReducedDemHeap2d;
namespace fs = std::filesystem;

// The reduced heap of cli_fixture.hpp, checkpointed every 2500 steps for the kill/resume tests.
const std::string kReduced = kReducedDemHeap2d + " --set checkpoint_steps=2500 --no-plot --quiet";
// The interruption tests signal a run up to 300 ms after its first checkpoint: with six times the
// reduced run's vibration it goes on for 0.96 s after that on an idle machine (the reduced one
// 0.42 s, too close once the pair forces were vectorised), so that the signal lands inside it.
const std::string kInterrupted = kReduced + " --set vibration_time=0.6";

int python(const std::string& script, const std::string& args) {
  const std::string cmd = "'" VIBROHEAP_TEST_PYTHON "' '" VIBROHEAP_SOURCE_DIR "/tests/cli/" + script + "' " + args;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class DemHeap : public Cli {
 protected:
  // Starts `vibroheap run` in the background; returns its pid.
  pid_t start(const std::string& out) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);
      const std::string cmd = "cd '" + dir_.string() + "' && exec '" VIBROHEAP_BINARY "' run " + kInterrupted + " --out " + out +
                              " >" + out + ".out 2>" + out + ".err";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    return pid;
  }
  // Waits until the run's first checkpoint exists, then `delay` longer.
  void wait_for_checkpoint(const std::string& out, std::chrono::milliseconds delay) {
    for (int i = 0; i < 600 && !fs::exists(dir_ / out / "checkpoint.h5"); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(dir_ / out / "checkpoint.h5")) << "the run never wrote a checkpoint";
    std::this_thread::sleep_for(delay);
  }
  void expect_every_h5_readable(const std::string& out) {
    int files = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / out)) {
      const std::string name = e.path().filename().string();
      if (name.size() < 3 || name.substr(name.size() - 3) != ".h5") continue;
      ++files;
      const std::string cmd = "h5dump -H '" + e.path().string() + "' >/dev/null 2>&1";
      EXPECT_EQ(std::system(cmd.c_str()), 0) << e.path() << " does not open with h5dump -H";
    }
    EXPECT_GT(files, 0);
  }
};

TEST_F(DemHeap, KilledRunResumesToTheSameBits) {
  ASSERT_EQ(run("run " + kInterrupted + " --out whole").code, 0);
  std::random_device seed;
  const int delay_ms = std::uniform_int_distribution<int>(0, 300)(seed);
  const pid_t pid = start("killed");
  wait_for_checkpoint("killed", std::chrono::milliseconds(delay_ms));
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_FALSE(fs::exists(dir_ / "killed" / "run.h5")) << "the run finished before the kill; delay " << delay_ms << " ms";
  expect_every_h5_readable("killed");
  const Result resumed = run("resume killed --quiet --no-plot");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(python("h5_compare.py", "'" + (dir_ / "whole/run.h5").string() + "' '" + (dir_ / "killed/run.h5").string() + "'"), 0)
      << "killed " << delay_ms << " ms after the first checkpoint";
}

TEST_F(DemHeap, InterruptWritesACheckpointAndResumeFinishes) {
  ASSERT_EQ(run("run " + kInterrupted + " --out whole").code, 0);
  const pid_t pid = start("stopped");
  wait_for_checkpoint("stopped", std::chrono::milliseconds(200));
  ::kill(-pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = vibroheap::testing::slurp(dir_ / "stopped.err");
  EXPECT_NE(err.find("checkpoint written to stopped/checkpoint.h5"), std::string::npos) << err;
  EXPECT_NE(err.find("continue with: vibroheap resume stopped"), std::string::npos) << err;
  expect_every_h5_readable("stopped");
  ASSERT_EQ(run("resume stopped --quiet --no-plot").code, 0);
  EXPECT_EQ(python("h5_compare.py", "'" + (dir_ / "whole/run.h5").string() + "' '" + (dir_ / "stopped/run.h5").string() + "'"), 0);
}

TEST_F(DemHeap, XdmfReferencesExistingDatasetsWithTheirShapes) {
  const Result r = run("run " + kReduced + " --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "out/run.xdmf"));
  EXPECT_EQ(python("xdmf_check.py", "'" + (dir_ / "out/run.xdmf").string() + "'"), 0);
}

// Issue 40: a terrain run's run.xdmf (each law's surfaces in time, as 2D rectilinear grids)
// references datasets of run.h5 that exist with the shapes it states.
TEST_F(Cli, TerrainXdmfReferencesExistingDatasetsWithTheirShapes) {
  const Result r = run("run '" VIBROHEAP_SOURCE_DIR "/studies/terrain_crater_on_slope/study.toml' --out terrain --no-plot --quiet "
                       "--set terrain.width=30 --set terrain.length=20 --set terrain.diameter=10 --set terrain.depth=1 "
                       "--set output_times=[0.0,0.05,0.1] --set 'laws=[{type = \"ndt\", friction = 0.7}, {type = \"roering1999\", "
                       "critical_slope = 0.7}]'");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "terrain/run.xdmf"));
  EXPECT_EQ(python("xdmf_check.py", "'" + (dir_ / "terrain/run.xdmf").string() + "'"), 0);
}

// ParaView 5.11 (Debian `paraview`, not installed by setup.sh: 440 MB) reads the snapshots.
TEST_F(DemHeap, ParaViewOpensTheXdmf) {
  if (!fs::exists("/usr/bin/pvbatch")) GTEST_SKIP() << "ParaView is not installed (apt-get install paraview)";
  const Result r = run("run " + kReduced + " --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string counts = "import h5py; c = h5py.File('" + (dir_ / "out/run.h5").string() +
                             "')['/particles/grains/count/value'][()]; print(int(c[0]), int(c[-1]))";
  const std::string cmd = "cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' -c \"" + counts + "\" > counts.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string n = vibroheap::testing::slurp(dir_ / "counts.txt");
  const std::string check = "cd '" + dir_.string() + "' && pvbatch '" VIBROHEAP_SOURCE_DIR "/tests/cli/paraview_check.py' out/run.xdmf " +
                            n.substr(0, n.find('\n')) + " > paraview.txt 2>&1";
  EXPECT_EQ(std::system(check.c_str()), 0) << vibroheap::testing::slurp(dir_ / "paraview.txt");
}

TEST_F(DemHeap, ReducedHeapSettlesNearTheAngleOfReposeAndRelaxes) {
  const Result r = run("run " + kReduced + " --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  // tanθ_c of a 16 d heap: the thesis's 0.36 with a wide band (small heaps scatter, LAMMPS 0.31–0.36 at 80 d).
  // The base carries the heap's weight to 0.1: settle_time = 40 stops a heap that still rings, because
  // the thesis's tangential springs are undamped (seeds 1–6 gave 0.93–1.004, and 0.91–1.04 with
  // another rebuild schedule; the bare column of tests/physics holds the balance to 1e-6).
  const std::string check =
      "import h5py, sys; f = h5py.File('" + (dir_ / "out/run.h5").string() +
      "'); h = f['/heap'].attrs; t = float(h['tan_repose']); w = float(h['settled_base_force_ratio']); "
      "g = f['/observables/grains/value'][()]; print(t, w, g[0], g[-1]); "
      "sys.exit(0 if 0.2 < t < 0.55 and abs(w - 1) < 0.1 and g[-1] < g[0] else 1)";
  EXPECT_EQ(std::system(("'" VIBROHEAP_TEST_PYTHON "' -c \"" + check + "\"").c_str()), 0);
  // The shear-band stage saw every analysis bin and accounted for each: an estimate or a reason.
  const std::string shear =
      "import h5py, sys; f = h5py.File('" + (dir_ / "out/run.h5").string() +
      "'); a = f['/analysis/shear_band'].attrs; n = f['/analysis/shear_band/thickness'].size; "
      "k = sum(int(a[x]) for x in ('estimates', 'no_estimate_thin_layer', 'no_estimate_too_few_points', 'no_estimate_fit_failed')); "
      "print(n, k); sys.exit(0 if n == k == f['/analysis/h/slope'].size and n > 0 else 1)";
  EXPECT_EQ(std::system(("'" VIBROHEAP_TEST_PYTHON "' -c \"" + shear + "\"").c_str()), 0);
}

// `vibroheap analyze` of a DEM run file runs the shear-band stage on its stored depth profiles and
// gives the run's own numbers.
TEST_F(DemHeap, AnalyzeOfARunFileRepeatsTheShearBandStage) {
  ASSERT_EQ(run("run " + kReduced + " --out out").code, 0);
  const Result a = run("analyze out/run.h5 --positions 2,4,6 --set slope_window=3 --set surface_velocity=false --out again --no-plot -q");
  ASSERT_EQ(a.code, 0) << a.err;
  const std::string check =
      "import h5py, numpy as np, sys; a = h5py.File('" + (dir_ / "out/run.h5").string() + "'); b = h5py.File('" +
      (dir_ / "again/run.h5").string() + "'); g = '/analysis/shear_band/'; "
      "same = all(np.array_equal(a[g + n][()], b[g + n][()], equal_nan=True) for n in ('thickness', 'surface_velocity', 'ratio', 'slope')); "
      "sys.exit(0 if same and a[g + 'thickness'].size > 0 else 1)";
  EXPECT_EQ(std::system(("'" VIBROHEAP_TEST_PYTHON "' -c \"" + check + "\"").c_str()), 0);
}

// vibrate = false (fig 4.2): the run settles, ends with the settled heap as its one snapshot, writes
// no profiles in time (nothing to analyse), and that heap starts a vibrated run.
TEST_F(DemHeap, SettleOnlyRunEndsWithTheSettledHeapForLaterRuns) {
  const Result r = run("run " + kReduced + " --set vibrate=false --out settled");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string check =
      "import h5py, sys; f = h5py.File('" + (dir_ / "settled/run.h5").string() +
      "'); t = float(f['/heap'].attrs['tan_repose']); c = f['/particles/grains/count/value'][()]; "
      "print(t, c); sys.exit(0 if 0.2 < t < 0.55 and len(c) == 1 and c[0] > 100 and '/profiles' not in f "
      "and '/analysis' not in f and 'heap/power_ratio_after_ramp' not in [x.decode() for x in f['/summary/name'][()]] else 1)";
  EXPECT_EQ(std::system(("'" VIBROHEAP_TEST_PYTHON "' -c \"" + check + "\"").c_str()), 0);
  const Result shaken = run("run " + kReduced + " --set initial_state=settled/run.h5 --out shaken");
  EXPECT_EQ(shaken.code, 0) << shaken.err;
}

// The instruction set and compiler that the doubles of a run depend on (FMA contraction, vector
// width): a stored reference is bitwise only where they are the same.
std::string build_signature() {
  std::ifstream cpu("/proc/cpuinfo");
  std::string line, flags;
  while (std::getline(cpu, line))
    if (line.rfind("flags", 0) == 0) break;
  for (const char* isa : {"avx512f", "avx2", "fma"})
    if ((" " + line + " ").find(std::string(" ") + isa + " ") != std::string::npos) flags += std::string(" ") + isa;
  return std::string("compiler ") + __VERSION__ + "\nisa" + flags + "\n";
}

// Issue 15: the same seed gives bitwise the run file of tests/data/dem_heap_2d_reduced (made before
// the DEM run moved into the framework), except for datasets added since and the /summary table.
// Regenerate only on purpose, after a change meant to alter the physics:
//   VIBROHEAP_REGENERATE_REFERENCE=1 build/tests/cli_tests --gtest_filter=DemHeap.SameSeedGivesTheStoredReferenceRun
TEST_F(DemHeap, SameSeedGivesTheStoredReferenceRun) {
  const fs::path reference = VIBROHEAP_SOURCE_DIR "/tests/data/dem_heap_2d_reduced";
  const Result r = run("run " + kReduced + " --out now");
  ASSERT_EQ(r.code, 0) << r.err;
  if (std::getenv("VIBROHEAP_REGENERATE_REFERENCE")) {
    fs::copy_file(dir_ / "now/run.h5", reference / "run.h5", fs::copy_options::overwrite_existing);
    std::ofstream(reference / "build.txt") << build_signature();
    GTEST_SKIP() << "regenerated " << reference;
  }
  std::stringstream stored;
  stored << std::ifstream(reference / "build.txt").rdbuf();
  if (stored.str() != build_signature())
    GTEST_SKIP() << "the reference was made by another compiler or instruction set (" << stored.str() << " vs "
                 << build_signature() << "); its bits do not carry over: regenerate it (see the comment above)";
  EXPECT_EQ(python("h5_compare.py", "'" + (reference / "run.h5").string() + "' '" + (dir_ / "now/run.h5").string() + "' --ignore /summary"), 0);
}

TEST_F(DemHeap, TheThesisTimeStepPairGivesItsStepsAndRecordsThem) {
  // time_step_pair = largest_grains: t_col of two d = 1 grains (0.02227 √(d/g)), so 5 ms periods of
  // 0.7 √(d/g) take 629 steps (887 from the shortest collision) and settling t_col/5.
  const Result r = run("run " + kReduced + " --set time_step_pair=largest_grains --out out");
  ASSERT_EQ(r.code, 0) << r.err;
  write("check.py",
        "import h5py, math\n"
        "a = h5py.File('out/run.h5', 'r')['heap'].attrs\n"
        "t = math.pi / math.sqrt(2e4 - 100)\n"
        "assert a['time_step_pair'] == 'largest_grains', a['time_step_pair']\n"
        "assert abs(a['collision_time'] - t) < 1e-12 * t, a['collision_time']\n"
        "assert a['steps_per_period'] == 629, a['steps_per_period']\n"
        "assert abs(a['dt_settle'] - t / 5) < 1e-15, a['dt_settle']\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " check.py").c_str()), 0);
}

TEST_F(DemHeap, TooLargeTimeStepIsRefusedWithTheFix) {
  // Refused when the study is validated, before any grain exists: the smallest grain the study may
  // draw (min_diameter = 1/√2) sets t_col. `validate` gives the same refusal as `run`.
  const std::string keys = kReduced.substr(0, kReduced.find(" --no-plot"));
  for (const std::string& command : {"run " + kReduced + " --out out", "validate " + keys}) {
    const std::string verb = command.substr(0, command.find(' '));
    const Result r = run(command + " --set vibration_dt=0.0011");
    EXPECT_EQ(r.code, 3) << verb;
    for (const char* part : {"error: --set vibration_dt=0.0011: vibration_dt = 0.0011: larger than t_col/20.0 = 0.0007894 √(d/g); "
                             "t_col = 0.01579 √(d/g) for two free grains of d = 0.707 (thesis (4.11))\n",
                             "  use vibration_dt <= 0.0007894, or set allow_large_timestep = true to run anyway\n"})
      EXPECT_NE(r.err.find(part), std::string::npos) << "missing '" << part << "' in\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out/run.h5"));
}

TEST_F(DemHeap, ResumeWithoutCheckpointSaysWhatToDo) {
  fs::create_directories(dir_ / "empty");
  const Result r = run("resume empty");
  EXPECT_EQ(r.code, 5);
  EXPECT_EQ(r.err, "error: no checkpoint in 'empty' (expected empty/checkpoint.h5)\n"
                   "  only checkpointing studies (dem_heap) can be resumed; rerun others with `vibroheap run`\n");
}

TEST_F(DemHeap, ThreadsOptionReachesTheEngine) {
  // Issue 18: --threads was passed through OMP_NUM_THREADS after OpenMP had read it, so the DEM used
  // every core. The engine reports the team that ran most of its steps and what was asked: at most
  // that many, fewer for this small heap (ThreadTeam), never more.
  for (const int threads : {1, 2}) {
    const std::string out = "t" + std::to_string(threads);
    const Result r = run("run " + kReduced + " --set threads=0 --threads " + std::to_string(threads) + " --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string check = "import h5py, sys; a = h5py.File('" + (dir_ / out / "run.h5").string() +
                              "')['/heap'].attrs; sys.exit(0 if int(a['threads_asked']) == " + std::to_string(threads) +
                              " and 1 <= int(a['threads']) <= " + std::to_string(threads) + " else 1)";
    EXPECT_EQ(std::system(("'" VIBROHEAP_TEST_PYTHON "' -c \"" + check + "\"").c_str()), 0) << threads;
  }
}

TEST_F(DemHeap, ResumeUntilLengthensAFinishedRunToTheBitsOfTheLongerRun) {
  // Issue 14: `resume DIR --until T` continues a finished run; the result is the run made with
  // vibration_time = T from the start.
  ASSERT_EQ(run("run " + kReduced + " --out short").code, 0);
  const Result r = run("resume short --until 0.15 --no-plot --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("lengthening the finished run"), std::string::npos) << r.err;
  ASSERT_EQ(run("run " + kReduced + " --set vibration_time=0.15 --out long").code, 0);
  const vibroheap::InputFile a(dir_ / "short/run.h5"), b(dir_ / "long/run.h5");
  for (const char* path : {"/profiles/h/time", "/profiles/h/value", "/observables/base_force/value", "/particles/grains/position/value"}) {
    const auto x = a.read_reals(path), y = b.read_reals(path);
    ASSERT_EQ(x.size(), y.size()) << path;
    EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(double))) << path;
  }
  const Result shorter = run("resume short --until 0.1 --no-plot --quiet");
  EXPECT_EQ(shorter.code, 2);
  EXPECT_NE(shorter.err.find("the run already covers vibration_time = 0.15 s"), std::string::npos) << shorter.err;
}

TEST_F(DemHeap, InitialStateShakesTheSettledHeapOfAnEarlierRun) {
  // Issue 14: a study can start from the heap another run settled, skipping the fill; its grains
  // are that run's first snapshot, put on the study's own base and settled again briefly.
  ASSERT_EQ(run("run " + kReduced + " --out source").code, 0);
  const Result r = run("run " + kReduced + " --set initial_state=source/run.h5 --set excitation.amplitude=0.06 --out shaken");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("grains from source/run.h5; settling them again"), std::string::npos) << r.out;
  const vibroheap::InputFile source(dir_ / "source/run.h5"), shaken(dir_ / "shaken/run.h5");
  EXPECT_EQ(shaken.string_attribute("/heap", "initial_state"), "source/run.h5");
  // The source heap stopped at settle_time = 40 still rings, so a few edge grains may roll off
  // while it settles again (4 of 196 with seed 1 in one build of the engine).
  const double before = source.read_reals("/particles/grains/count/value").front();
  const double after = shaken.read_reals("/particles/grains/count/value").front();
  EXPECT_LE(after, before);
  EXPECT_GE(after, 0.95 * before);
  double settle_time = 0;
  for (const auto& [name, v] : shaken.numeric_attributes("/heap"))
    if (name == "settle_time") settle_time = v;
  EXPECT_GT(settle_time, 0.0);
  EXPECT_LT(settle_time, 0.2) << "a settled heap needs no full settling";
  const Result missing = run("run " + kReduced + " --set initial_state=nowhere.h5 --out nothing");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("initial_state = \"nowhere.h5\": no such file: nowhere.h5"), std::string::npos) << missing.err;
}

TEST_F(DemHeap, InitialStateReadsALammpsDumpAndLeavesItsBaseOut) {
  // The heap of a vibroheap run written as LAMMPS writes ../shared/bench/lammps's heaps (dump
  // custom, lengths in d, base grains of type 2): the same grains start the study.
  ASSERT_EQ(run("run " + kReduced + " --out source").code, 0);
  const vibroheap::InputFile source(dir_ / "source/run.h5");
  std::vector<std::size_t> shape;
  const auto x = source.read_reals("/particles/grains/position/value", &shape);
  const auto radius = source.read_reals("/particles/grains/radius/value");
  const auto n = static_cast<std::size_t>(source.read_reals("/particles/grains/count/value").front());
  std::ostringstream dump;
  dump.precision(17);
  dump << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n" << n + 2 << "\nITEM: BOX BOUNDS pp pp pp\n-30 30\n-10 40\n-0.5 0.5\n"
       << "ITEM: ATOMS id type x y radius vx vy\n";
  dump << "9001 2 -0.5 0 0.5 0 0\n9002 2 0.5 0 0.5 0 0\n";  // base grains: left out
  const double d = 0.5e-3;
  for (std::size_t k = 0; k < n; ++k)
    dump << k + 1 << " 1 " << x[2 * k] / d << " " << x[2 * k + 1] / d << " " << radius[k] / d << " 0 0\n";
  write("heap.dump", dump.str());
  const Result r = run("run " + kReduced + " --set initial_state=heap.dump --out from_dump");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find(std::to_string(n) + " grains from heap.dump"), std::string::npos) << r.out;
  write("bad.dump", "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: ATOMS id type x y radius\n1 1 500.0 3.0 0.5\n");
  const Result bad = run("run " + kReduced + " --set initial_state=bad.dump --out bad");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("lies off this study's base"), std::string::npos) << bad.err;
}

TEST_F(DemHeap, ThePythonReadingExampleRunsAndExportWritesCsv) {
  // Issue 17: docs/python.md's example reads every group of a DEM run file; export csv writes
  // tables that `fit` reads back.
  ASSERT_EQ(run("run " + kReduced + " --out r").code, 0);
  const std::string cmd = "'" VIBROHEAP_TEST_PYTHON "' '" VIBROHEAP_SOURCE_DIR "/docs/examples/read_run.py' '" +
                          (dir_ / "r/run.h5").string() + "' > '" + (dir_ / "py.txt").string() + "' 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << vibroheap::testing::slurp(dir_ / "py.txt");
  const std::string printed = vibroheap::testing::slurp(dir_ / "py.txt");
  for (const char* line : {"study: dem_heap seed 1", "fit h/ndt:", "  efficiency", "particles: ", "heap: tan(theta_c) = "})
    EXPECT_NE(printed.find(line), std::string::npos) << line << " missing in:\n" << printed;
  Result r = run("export csv r/run.h5 /analysis/h --out a.csv");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(vibroheap::testing::slurp(dir_ / "a.csv").find("# units: flux=m^2/s, height=m, mean_velocity=m/s"), std::string::npos);
  r = run("fit ndt a.csv --set missing=drop --set friction=0.8 --out refit --no-plot -q");
  EXPECT_EQ(r.code, 0) << r.err;
  r = run("export csv r/run.h5 /fits/h/ndt --out f.csv");
  ASSERT_EQ(r.code, 0);
  EXPECT_NE(vibroheap::testing::slurp(dir_ / "f.csv").find("\nefficiency,"), std::string::npos);
  r = run("export csv r/run.h5 /fits/h/nd");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("has no group '/fits/h/nd'"), std::string::npos) << r.err;
}

}  // namespace
