// Requirement (issue 13): no input crashes vibroheap or passes as a result. One test per class of
// defect found by trying it as a hostile user would: each checks the documented exit code
// (docs/errors.md), the message, and that no partial or complete-looking output is left.
#include <signal.h>

#include <chrono>
#include <thread>

#include "cli_fixture.hpp"

namespace {

using vibroheap::testing::Cli;
using vibroheap::testing::Result;
using vibroheap::testing::kReducedDemHeap2d;
using vibroheap::testing::slurp;
namespace fs = std::filesystem;

const std::string kStudies = VIBROHEAP_SOURCE_DIR "/studies/";
const std::string kDem2d = "'" + kStudies + "dem_heap_2d/study.toml'";
const std::string kReducedDem = kReducedDemHeap2d + " --set analysis.positions=[2.0,4.0,6.0]";
const std::string kSmallRelax = "'" + kStudies + "continuum_relaxation/study.toml' --set cell_size=2.0 --set 'output_times=[0.0, 0.5, 1.0]'";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Exit codes of a shell command line run in `dir`.
int shell(const fs::path& dir, const std::string& command) {
  const int status = std::system(("cd '" + dir.string() + "' && " + command).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(Cli, OverdampedContactIsRefusedAtValidationWithTheNumbers) {
  // Was: "settled after -nan", dt = inf, 0 steps per period, exit 0.
  const Result r = run("validate " + kDem2d + " --set contact.normal_stiffness=1.0");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_TRUE(contains(r.err, "contact: no time step can be derived for two free grains of d = 0.707: the contact is overdamped: "
                              "η_n² = 100 ≥ 4 k_n m* = 1"))
      << r.err;
  EXPECT_TRUE(contains(r.err, "raise normal_stiffness above 100 or lower normal_damping below 1")) << r.err;
}

TEST_F(Cli, TimeStepsAboveTheThesisLimitsAreRefusedByValidate) {
  // Was: settle_resolution = 2 and vibration_resolution = 2 ran and exited 0; validate checked nothing.
  Result r = run("validate " + kDem2d + " --set settle_resolution=2");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(contains(r.err, "settle_resolution = 2.0: dt = t_col/2.0 is above the thesis's t_col/5 for building (§4.1)")) << r.err;
  r = run("validate " + kDem2d + " --set vibration_resolution=2");
  EXPECT_EQ(r.code, 3);
  EXPECT_TRUE(contains(r.err, "use vibration_resolution >= 20, or set allow_large_timestep = true")) << r.err;
  r = run("validate " + kDem2d + " --set vibration_resolution=2 --set allow_large_timestep=true");
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST_F(Cli, InfinityAndNanPassNoConstraint) {
  for (const std::string set : {"excitation.frequency=inf", "vibration_time=inf", "radius=-inf", "grain_diameter=nan"}) {
    const Result r = run("validate " + kDem2d + " --set " + set);
    EXPECT_EQ(r.code, 2) << set << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "is not a finite number") || contains(r.err, "is not a number")) << set << "\n" << r.err;
  }
}

TEST_F(Cli, SizesBeyondTheMachinesMemoryAreRefusedUpFront) {
  // Was: radius = 1e308 ended in bad_alloc after 30 s.
  const auto started = std::chrono::steady_clock::now();
  Result r = run("run " + kDem2d + " --set radius=1e308 --out out --quiet --no-plot");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "the heap needs about inf GiB")) << r.err;
  r = run("run " + kDem2d + " --set radius=4000 --out out --quiet --no-plot");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "radius = 4000.0: the heap needs about")) << r.err;
  r = run("validate '" + kStudies + "continuum_relaxation/study.toml' --set radius=1e15 --set cell_size=1.0");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "needs about")) << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 20.0);
  expect_no_output();
}

TEST_F(Cli, DiskFullExitsFiveAndLeavesNoPartialFile) {
  // A file-size limit makes every write beyond it fail as a full disk does (the signal it would
  // raise is ignored, so write() returns EFBIG). Was: exit 139 in HDF5's exit handler.
  const std::string limited = "trap '' XFSZ; ulimit -f 40; '" VIBROHEAP_BINARY "' ";
  EXPECT_EQ(shell(dir_, limited + "run " + kSmallRelax + " --set frame_interval=0.01 --out out --quiet --no-plot 2>err.txt"), 5);
  EXPECT_TRUE(contains(slurp(dir_ / "err.txt"), "(File too large)")) << slurp(dir_ / "err.txt");
  expect_no_output();
  ASSERT_EQ(run("run " + kSmallRelax + " --set frame_interval=0.01 --out relax --quiet --no-plot").code, 0);
  EXPECT_EQ(shell(dir_, "trap '' XFSZ; ulimit -f 8; '" VIBROHEAP_BINARY "' analyze relax/run.h5 --group /profiles/h_ndt --out an "
                        "--quiet --no-plot 2>/dev/null"),
            5);
  expect_no_output("an");
  // The DEM: the run fails with 5, and its last checkpoint is still there to resume from.
  EXPECT_EQ(shell(dir_, "trap '' XFSZ; ulimit -f 200; '" VIBROHEAP_BINARY "' run " + kReducedDem +
                            " --set checkpoint_steps=2500 --out dem --quiet --no-plot >/dev/null 2>&1"),
            5);
  expect_no_output("dem");
  EXPECT_TRUE(fs::exists(dir_ / "dem/checkpoint.h5"));
  const Result resumed = run("resume dem --quiet --no-plot --threads 1");
  EXPECT_EQ(resumed.code, 0) << resumed.err;
}

TEST_F(Cli, FitsThatFailOrCannotDetermineAParameterExitFour) {
  // Was: NO_CONVERGENCE or a rank-deficient fit exited 0 with σ = 0, inf or 2e11.
  write("same.csv", "# units: slope=1, flux=mm^2/s\nslope,flux\n0.2,1.0\n0.2,1.1\n0.2,0.9\n0.2,1.0\n");
  Result r = run("fit roering1999 same.csv --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 4);
  EXPECT_TRUE(contains(r.err, "roering1999: the data do not determine diffusivity, critical_slope")) << r.err;
  expect_no_output();
  ASSERT_EQ(run("run " + kSmallRelax + " --set frame_interval=0.05 --out relax --quiet --no-plot").code, 0);
  r = run("fit relaxation_sequence relax/run.h5 --label h_ndt --set max_iterations=1 --set rtol=1e-6 --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_TRUE(contains(r.err, "relaxation_sequence: the fit did not converge (NO_CONVERGENCE after")) << r.err;
  expect_no_output();
  // Weights 1/σ² need σ > 0.
  write("agg.csv", "efficiency,stddev\n0.05,0.01\n0.06,0\n0.07,0.01\n");
  r = run("fit aggregate agg.csv --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "aggregate: row 1 has stddev = 0.000000")) << r.err;
  // A fit Ceres gives up on says why in vibroheap's words, without glog's lines on the terminal.
  write("huge.csv", "# units: slope=1, mean_velocity=mm/s\nslope,mean_velocity\n0.1,1e300\n0.2,-1e300\n0.3,1e300\n0.35,1\n");
  r = run("fit ndt huge.csv --set fix_friction=false --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 4);
  EXPECT_EQ(r.err.rfind("error: ndt: the fit did not converge (FAILURE after", 0), 0u) << r.err;
  EXPECT_FALSE(contains(r.err, "InitGoogleLogging")) << r.err;
  expect_no_output();
}

TEST_F(Cli, ASequenceThatDoesNotChangeIsRefusedBeforeTheSolverRuns) {
  // Was: > 300 s of silent solver runs on a static heap.
  std::string csv = "# geometry: axisymmetric\n# units: time=s, r=mm, h=mm\ntime,r,h\n";
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i <= 40; ++i) csv += std::to_string(0.1 * k) + "," + std::to_string(i) + "," + std::to_string(10 - 0.2 * i) + "\n";
  write("static.csv", csv);
  const auto started = std::chrono::steady_clock::now();
  const Result r = run("fit relaxation_sequence static.csv --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "the profiles do not change from the first frame to the last")) << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 10.0);
}

TEST_F(Cli, ProfilesFromRunFilesObeyTheCsvRules) {
  // Was: NaN or negative h, or unordered r or time in /profiles/h gave exit 0 with NaN results.
  ASSERT_EQ(run("run " + kSmallRelax + " --out relax --quiet --no-plot").code, 0);
  for (const std::string damage : {"v = g['value'][()]; v[1, 3] = float('nan'); g['value'][...] = v",
                                   "v = g['value'][()]; v[2, 0] = -1e-3; g['value'][...] = v",
                                   "r = g['r'][()]; r[[2, 3]] = r[[3, 2]]; g['r'][...] = r",
                                   "t = g['time'][()]; t[1] = t[0]; g['time'][...] = t"}) {
    fs::copy_file(dir_ / "relax/run.h5", dir_ / "bad.h5", fs::copy_options::overwrite_existing);
    write("damage.py", "import h5py\ng = h5py.File('bad.h5', 'r+')['profiles/h_ndt']\n" + damage + "\n");
    ASSERT_EQ(shell(dir_, "'" VIBROHEAP_TEST_PYTHON "' damage.py"), 0);
    const Result r = run("analyze bad.h5 --group /profiles/h_ndt --out out --no-plot --quiet");
    EXPECT_EQ(r.code, 2) << damage << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "bad.h5:/profiles/h_ndt: ")) << r.err;
    expect_no_output();
  }
  const Result r = run("analyze relax/run.h5 --group /profiles/h_ndt --positions 10,50 --out out --no-plot --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "analysis position 50 mm lies outside the data's r range")) << r.err;
}

// Starts `fit relaxation_sequence` on relax/run.h5 in the background and, once its progress line
// shows that the solver iterations have begun, sends `signals` (e.g. "-INT" or "-INT; sleep 0.01;
// kill -INT"); returns the exit code. Waiting for the progress line instead of a fixed time keeps
// the test independent of how fast the machine is.
int interrupt_fit(const fs::path& dir, const std::string& set, const std::string& signals) {
  const std::string fit = "'" VIBROHEAP_BINARY "' fit relaxation_sequence relax/run.h5 --label h_ndt --out out --no-plot " + set;
  return shell(dir, "(" + fit + " 2>err.txt & pid=$!; for i in $(seq 400); do grep -q 'fit relaxation_sequence (iterations' err.txt "
                    "&& break; sleep 0.05; done; kill " + signals + " $pid; wait $pid; exit $?)");
}

TEST_F(Cli, FitStopsOnSigintAndSigtermAndRemovesItsPartialFile) {
  // Was: analyze and fit ignored SIGINT for minutes; SIGTERM left a 7 MB run.h5.partial. (analyze
  // looks for the signal at every time bin, fit at every Ceres iteration: the fit is the long one.)
  ASSERT_EQ(run("run '" + kStudies + "continuum_relaxation/study.toml' --set frame_interval=0.01 "
                "--set 'output_times=[0.0, 3.0]' --out relax --quiet --no-plot").code, 0);
  for (const auto& [signal, code] : {std::pair{"-INT", 130}, std::pair{"-TERM", 143}}) {
    const auto started = std::chrono::steady_clock::now();
    EXPECT_EQ(interrupt_fit(dir_, "", signal), code);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 30.0);
    EXPECT_TRUE(contains(slurp(dir_ / "err.txt"), "during fit relaxation_sequence; partial output removed")) << slurp(dir_ / "err.txt");
    expect_no_output();
  }
}

TEST_F(Cli, ASecondSignalStopsAtOnce) {
  // The first SIGINT is looked for between solver iterations (seconds each at rtol 1e-13); a
  // second one, 10 ms later, does not wait: partial files removed, exit 130 at once.
  ASSERT_EQ(run("run '" + kStudies + "continuum_relaxation/study.toml' --set frame_interval=0.01 "
                "--set 'output_times=[0.0, 3.0]' --out relax --quiet --no-plot").code, 0);
  EXPECT_EQ(interrupt_fit(dir_, "--set rtol=1e-13", "-INT $pid; sleep 0.01; kill -INT"), 130);
  const std::string err = slurp(dir_ / "err.txt");
  EXPECT_EQ(err.substr(err.rfind("error:")), "error: second signal: stopped at once; partial output removed\n") << err;
  expect_no_output();
}

TEST_F(Cli, DamagedCheckpointsAreRefusedNotTrusted) {
  // Was: a partner index out of range made resume segfault; radii of −1 finished with exit 0.
  ASSERT_EQ(run("run " + kReducedDem + " --out dem --quiet --no-plot").code, 0);
  for (const std::string damage : {"d = f['dem/contacts/partner']; v = d[()]; v[0] = 1e6; d[...] = v",
                                   "d = f['dem/grains/radius']; v = d[()]; v[-1] = -1; d[...] = v",
                                   "d = f['dem/grains/position']; v = d[()]; v[7] = float('nan'); d[...] = v",
                                   "del f['dem/contacts/history']",
                                   // Named state (issue 15): the driver's counters and a measurement's accumulators.
                                   "f['study/numbers/steps_per_period'][...] = [0]",
                                   "f['study/numbers/settled_grains'][...] = [-3]",
                                   "n = 'study/numbers/measurement.depth_profiles.count_1'; v = f[n][()]; del f[n]; f[n] = v[:5]"}) {
    fs::remove_all(dir_ / "bad");
    fs::copy(dir_ / "dem", dir_ / "bad", fs::copy_options::recursive);
    fs::remove(dir_ / "bad/run.h5");
    write("damage.py", "import h5py\nf = h5py.File('bad/checkpoint.h5', 'r+')\n" + damage + "\n");
    ASSERT_EQ(shell(dir_, "'" VIBROHEAP_TEST_PYTHON "' damage.py"), 0);
    const Result r = run("resume bad --quiet --no-plot --threads 1");
    EXPECT_EQ(r.code, 5) << damage << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "is damaged: ")) << r.err;
    expect_no_output("bad");
  }
  // A checkpoint of the vibroheap before named state (its time steps as one array "dt") is said to
  // be older, not damaged.
  fs::remove_all(dir_ / "old");
  fs::copy(dir_ / "dem", dir_ / "old", fs::copy_options::recursive);
  write("age.py", "import h5py\nf = h5py.File('old/checkpoint.h5', 'r+')\nn = f['study/numbers']\n"
                  "n['dt'] = [n['dt_settle'][0], n['dt_vibration'][0], n['dt_now'][0]]\ndel n['dt_settle']\n"
                  "f['study'].attrs['numbers'] = f['study'].attrs['numbers'].replace('dt_settle\\n', 'dt\\n')\n");
  ASSERT_EQ(shell(dir_, "'" VIBROHEAP_TEST_PYTHON "' age.py"), 0);
  const Result old = run("resume old --quiet --no-plot --threads 1");
  EXPECT_EQ(old.code, 5) << old.err;
  EXPECT_TRUE(contains(old.err, "was written by an older vibroheap")) << old.err;
}

TEST_F(Cli, AnUnfinishedRunIsNeverOverwrittenSilently) {
  ASSERT_EQ(run("run " + kReducedDem + " --out dem --quiet --no-plot").code, 0);
  write("unfinish.py", "import h5py\nh5py.File('dem/checkpoint.h5', 'r+')['study/texts'].attrs['phase'] = 'vibrate'\n");
  ASSERT_EQ(shell(dir_, "'" VIBROHEAP_TEST_PYTHON "' unfinish.py"), 0);
  const auto checkpoint_time = fs::last_write_time(dir_ / "dem/checkpoint.h5");
  Result r = run("run " + kReducedDem + " --out dem --quiet --no-plot");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "'dem' holds an unfinished run (dem/checkpoint.h5)\n  continue it with `vibroheap resume dem`")) << r.err;
  EXPECT_EQ(fs::last_write_time(dir_ / "dem/checkpoint.h5"), checkpoint_time);
  r = run("run " + kReducedDem + " --out dem --no-plot --overwrite");
  EXPECT_EQ(r.code, 0) << r.err;
  // A finished result is replaced, and the user is told.
  r = run("run " + kSmallRelax + " --out relax --no-plot");
  ASSERT_EQ(r.code, 0);
  r = run("run " + kSmallRelax + " --out relax --no-plot");
  EXPECT_TRUE(contains(r.err, "note: replacing the earlier result in relax once this run is complete")) << r.err;
}

TEST_F(Cli, HostileStudyFilesGetMessagesNotCrashes) {
  // Deep nesting overflowed toml11's recursion (SIGSEGV).
  write("deep.toml", "type = \"excitation_trace\"\nend_time = 0.01\nx = " + std::string(20000, '[') + std::string(20000, ']') + "\n");
  Result r = run("validate deep.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "error: deep.toml:3:69: arrays or inline tables nested deeper than 64 levels");
  // A byte-order mark is skipped; an integer names a numeric choice; a directory is an I/O error.
  write("bom.toml", "\xEF\xBB\xBFtype = \"excitation_trace\"\nend_time = 0.01\n");
  EXPECT_EQ(run("validate bom.toml").code, 0);
  EXPECT_EQ(run("validate " + kDem2d + " --set dimension=3").code, 0);
  fs::create_directories(dir_ / "folder");
  r = run("validate folder");
  EXPECT_EQ(r.code, 5);
  EXPECT_EQ(r.err, "error: folder: is a directory, not a study file\n  give the study's TOML file\n");
  // A seed beyond 64 bits was clamped silently.
  write("seed.toml", "type = \"excitation_trace\"\nend_time = 0.01\nseed = 99999999999999999999\n");
  r = run("validate seed.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "seed.toml:3:8: integer beyond the 64-bit range")) << r.err;
  // --set reaches array elements.
  r = run("validate '" + kStudies + "continuum_relaxation/study.toml' --set fits.0.friction=-1");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "fits.0.friction = -1.0 violates friction > 0")) << r.err;
  r = run("validate '" + kStudies + "continuum_relaxation/study.toml' --set fits.friction=0.5");
  EXPECT_TRUE(contains(r.err, "'fits' is an array, not a table, so 'fits.friction' cannot be set\n"
                              "  address an element by its index from 0: --set fits.0.friction=...")) << r.err;
}

TEST_F(Cli, CommandLineMistakesGetSuggestions) {
  Result r = run("rnu study.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "error: unknown command 'rnu'; did you mean 'run'?");
  r = run("run x.toml --threads -1");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.err, "--threads: Value -1 not in range 0 to 4096")) << r.err;
}

TEST_F(Cli, PlotOfATruncatedRunFileSaysSoWithoutATraceback) {
  ASSERT_EQ(run("run " + kSmallRelax + " --out relax --quiet --no-plot").code, 0);
  fs::create_directories(dir_ / "cut");
  const std::string bytes = slurp(dir_ / "relax/run.h5");
  std::ofstream(dir_ / "cut/run.h5", std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  const Result r = run("plot cut");
  EXPECT_EQ(r.code, 5);
  EXPECT_EQ(r.err, "error: 'cut/run.h5' is not a readable HDF5 file (truncated or damaged?); nothing to plot\n"
                   "  run the study again to rewrite it\n");
}

TEST_F(Cli, SurfaceVelocityOfASmoothContinuumRunIsNoEstimate) {
  // Was: v_t0 = −23 mm/s with "correlation" 1.94 from the default study's smooth profiles.
  ASSERT_EQ(run("run " + kSmallRelax + " --set frame_interval=0.02 --out relax --quiet --no-plot").code, 0);
  const Result r = run("analyze relax/run.h5 --group /profiles/h_ndt --out an --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "without surface velocity (no texture or no accepted lag)")) << r.out;
  write("check.py",
        "import h5py, numpy as np\ng = h5py.File('an/run.h5')['analysis/h']\n"
        "assert not np.isfinite(g['surface_velocity'][()]).any()\n"
        "assert g.attrs['bins_without_surface_velocity'] == g['surface_velocity'].size\n");
  EXPECT_EQ(shell(dir_, "'" VIBROHEAP_TEST_PYTHON "' check.py"), 0);
}

TEST_F(Cli, RunFilesThatHdf5LoopsOnOrCrashesOnEndWithExitFive) {
  // Found by the fuzz harness (tests/fuzz/regressions): damaged run files on which HDF5 1.10 loops
  // forever (seed 3, case 2726) or copies past a buffer (seed 7, case 10021) while reading a
  // string attribute from a corrupt global heap.
  for (const std::string name : {"hdf5_loops_on_global_heap", "hdf5_crashes_on_global_heap"}) {
    ASSERT_EQ(shell(dir_, "gzip -dc '" VIBROHEAP_SOURCE_DIR "/tests/fuzz/regressions/" + name + ".h5.gz' > " + name + ".h5"), 0);
    const auto started = std::chrono::steady_clock::now();
    const int code = shell(dir_, "VIBROHEAP_READ_TIMEOUT=2 '" VIBROHEAP_BINARY "' fit ndt " + name +
                                     ".h5 --label h_ndt --out out --no-plot --quiet 2>err.txt");
    EXPECT_EQ(code, 5) << name << ": " << slurp(dir_ / "err.txt");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 30.0);
    EXPECT_TRUE(contains(slurp(dir_ / "err.txt"), "error: reading '" + name + ".h5' ")) << slurp(dir_ / "err.txt");
    expect_no_output();
  }
}

}  // namespace
