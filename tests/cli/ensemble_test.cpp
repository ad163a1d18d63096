// Requirement (issue 14): sweeps run every point as its own process and link derived values, so a
// sweep over the plate amplitude fits the true c at every point; a sweep point is bitwise the
// single run with the same settings; a sweep killed with SIGKILL finishes on rerun without
// rerunning finished points; shards partition the points; bad sweeps fail before any point runs.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <thread>

#include "cli_fixture.hpp"
#include "vibroheap/io/output_file.hpp"

namespace {

using vibroheap::testing::Cli;
using vibroheap::testing::Result;
using vibroheap::testing::slurp;
namespace fs = std::filesystem;

// ensemble.csv as column name → cells.
std::map<std::string, std::vector<std::string>> read_csv(const fs::path& path) {
  std::istringstream in(slurp(path));
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, std::vector<std::string>> columns;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream s(l);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    return cells;
  };
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = split(line);
      continue;
    }
    const auto cells = split(line);
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) columns[header[i]].push_back(cells[i]);
  }
  return columns;
}

const std::string kStudy = std::string("'") + VIBROHEAP_SOURCE_DIR + "/studies/continuum_relaxation/study.toml'";

TEST_F(Cli, AnAmplitudeSweepFitsTheTrueEfficiencyAtEveryPoint) {
  // The fits' v_vib follows each point's excitation: with a typed copy, A = 0.08 mm gave c = 0.136.
  const Result r = run("run " + kStudy + " --out sweep --sweep excitation.amplitude=0.04,0.06,0.08 --jobs 2 --no-plot -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto table = read_csv(dir_ / "sweep" / "ensemble.csv");
  ASSERT_EQ(table.at("status"), (std::vector<std::string>{"done", "done", "done"}));
  EXPECT_EQ(table.at("excitation.amplitude"), (std::vector<std::string>{"0.04", "0.06", "0.08"}));
  for (std::size_t i = 0; i < 3; ++i) {
    const double c = std::stod(table.at("fits/h_ndt/ndt/efficiency")[i]);
    EXPECT_NEAR(c / 0.068, 1.0, 0.02) << "point " << i << ": c = " << c;
    const double v = std::stod(table.at("derived/vibration_velocity")[i]);
    EXPECT_NEAR(v, std::stod(table.at("excitation.amplitude")[i]) * 1e-3 * 2 * 3.14159265358979323846 * 200, 1e-15);
  }
  EXPECT_NE(slurp(dir_ / "sweep" / "ensemble.csv").find("excitation.amplitude=mm"), std::string::npos) << "units header";
}

TEST_F(Cli, TheFig37PointOfASweepIsBitwiseTheSingleRun) {
  ASSERT_EQ(run("run " + kStudy + " --out sweep --sweep excitation.amplitude=0.04,0.05 --no-plot -q").code, 0);
  ASSERT_EQ(run("run " + kStudy + " --out single --no-plot -q").code, 0);
  const vibroheap::InputFile point(dir_ / "sweep/points/000-excitation.amplitude=0.04/run.h5"), single(dir_ / "single/run.h5");
  for (const char* path : {"/profiles/h/value", "/profiles/h_ndt_shear_band/value", "/analysis/h_ndt/mean_velocity",
                           "/fits/h_ndt/ndt/value", "/fits/h_ndt/ndt/stddev", "/fits/h_ndt/ndt/covariance"}) {
    const auto a = point.read_reals(path), b = single.read_reals(path);
    ASSERT_EQ(a.size(), b.size()) << path;
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double))) << path << " differs";
  }
}

TEST_F(Cli, ATypedVibrationVelocityThatContradictsTheExcitationIsRefused) {
  const Result r = run("validate " + kStudy + " --set fits.0.vibration_velocity=60");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("fits.0.vibration_velocity = 60.0: contradicts the study: v_vib(0) of the study's excitation "
                       "[excitation] (sinusoidal) is 50.26548246 mm/s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fix: remove 'fits.0.vibration_velocity'"), std::string::npos) << r.err;
  // The same value as the excitation's, typed, is accepted; so is any value for a lab CSV.
  EXPECT_EQ(run("validate " + kStudy + " --set fits.0.vibration_velocity=50.26548245743669").code, 0);
  const std::string csv = std::string("'") + VIBROHEAP_SOURCE_DIR + "/studies/fit_lab_data/sample_profiles.csv'";
  write("lab.toml", "type = \"fit_lab_data\"\nfile = " + csv + "\n[analysis]\ntype = \"profile_analysis\"\n"
                    "[[fits]]\ntype = \"ndt\"\nvibration_velocity = 60.0\nmissing = \"drop\"\n");
  EXPECT_EQ(run("validate lab.toml").code, 0);
}

TEST_F(Cli, FitOfARunFileFollowsTheRunsExcitation) {
  ASSERT_EQ(run("run " + kStudy + " --out a8 --set excitation.amplitude=0.08 --no-plot -q").code, 0);
  const Result r = run("fit ndt a8/run.h5 --label h_ndt --set fix_friction=false --set missing=drop --out refit --no-plot -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const vibroheap::InputFile in(dir_ / "a8/run.h5"), refit(dir_ / "refit/run.h5");
  EXPECT_EQ(in.read_reals("/fits/h_ndt/ndt/value"), refit.read_reals("/fits/h_ndt/ndt/value"));
  EXPECT_EQ(run("fit ndt a8/run.h5 --label h_ndt --set vibration_velocity=50 --out bad --no-plot -q").code, 2);
}

TEST_F(Cli, BadSweepsFailBeforeAnyPointRunsNamingThePoint) {
  Result r = run("run " + kStudy + " --out s --sweep excitation.amplitud=0.03,0.04 -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("in every sweep point: unknown key 'excitation.amplitud' in excitation 'sinusoidal'; did you mean "
                       "'amplitude'?"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s"));
  r = run("run " + kStudy + " --out s --sweep excitation.amplitude=0.03,-0.04 -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("in sweep point 001-excitation.amplitude=-0.04: excitation.amplitude = -0.04 violates amplitude > 0"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "s"));
  write("zip.toml", "type = \"continuum_relaxation\"\n[sweep]\nmode = \"zip\"\n\"laws.0.efficiency\" = [0.05, 0.06]\n"
                    "\"excitation.amplitude\" = [0.03]\n");
  r = run("run zip.toml --out s -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: zip.toml:5:2: zip sweep: 'excitation.amplitude' has 1 values but 'laws.0.efficiency' has 2\n"
                   "  zip runs the axes in lock-step, so every axis needs the same number of values; or use mode = \"grid\"\n");
  EXPECT_FALSE(fs::exists(dir_ / "s"));
}

TEST_F(Cli, ShardsPartitionTheSweepAndCollectJoinsThem) {
  const std::string sweep = " --sweep laws.0.efficiency=0.05,0.06,0.068,0.07,0.08 --no-plot -q";
  std::set<std::string> seen;
  for (int shard = 0; shard < 3; ++shard) {
    ASSERT_EQ(run("run " + kStudy + " --out s --shard " + std::to_string(shard) + "/3" + sweep).code, 0);
    std::set<std::string> now;
    for (const auto& e : fs::directory_iterator(dir_ / "s/points"))
      if (fs::exists(e.path() / "run.h5")) now.insert(e.path().filename().string());
    std::set<std::string> added;
    for (const auto& n : now)
      if (!seen.count(n)) added.insert(n);
    EXPECT_EQ(added.size(), shard < 2 ? 2u : 1u) << "shard " << shard;
    for (const auto& n : added) EXPECT_EQ(std::stoi(n.substr(0, 3)) % 3, shard) << n;
    seen = now;
  }
  EXPECT_EQ(seen.size(), 5u);
  EXPECT_FALSE(fs::exists(dir_ / "s/ensemble.csv")) << "a shard does not collect";
  ASSERT_EQ(run("collect s --no-plot -q").code, 0);
  EXPECT_EQ(read_csv(dir_ / "s/ensemble.csv").at("status"), std::vector<std::string>(5, "done"));
  EXPECT_EQ(run("run " + kStudy + " --out s --shard 3/3" + sweep).code, 2);
}

// Points ran the study file as it was when they started: editing it during a sweep changed the
// later points (a key the sweep's binary did not know made them fail). They run the text the sweep
// recorded in sweep.json.
TEST_F(Cli, ASweepRunsTheStudyAsItReadItEvenIfTheFileChangesMidRun) {
  fs::copy_file(VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml", dir_ / "study.toml");
  write("sweep.sh", "'" VIBROHEAP_BINARY "' run study.toml --out s --sweep laws.0.efficiency=0.05,0.06,0.07 --jobs 1 --no-plot -q "
                    ">out.txt 2>err.txt &\npid=$!\nwhile [ ! -d s/points ]; do sleep 0.02; done\n"
                    "echo 'this is no longer a study' > study.toml\nwait $pid\necho $? > rc.txt\n");
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && bash sweep.sh").c_str()), 0);
  EXPECT_EQ(slurp(dir_ / "rc.txt"), "0\n") << slurp(dir_ / "err.txt");
  EXPECT_EQ(read_csv(dir_ / "s/ensemble.csv").at("status"), std::vector<std::string>(3, "done"));
}

// A fit that cannot be made fails the command (exit 3) but no longer costs the run: run.h5 holds
// the measurements and the reason; a sweep runs such a point again instead of taking it as done.
TEST_F(Cli, AFailedFitKeepsTheRunsMeasurementsAndItsSweepPointIsRunAgain) {
  const std::string steep = " --set fits.0.fix_friction=true --set fits.0.friction=0.1 --no-plot -q";
  const Result r = run("run " + kStudy + " --out one" + steep);
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("the data reach slope"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("note: the run's measurements are saved in one/run.h5"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "one/run.h5"));
  const vibroheap::InputFile in(dir_ / "one/run.h5");
  EXPECT_TRUE(in.exists("/profiles/h_ndt/value"));
  EXPECT_NE(in.string_attribute("/fits", "failed").find("the data reach slope"), std::string::npos);
  const std::string sweep = " --sweep laws.0.efficiency=0.05,0.06" + steep;
  EXPECT_EQ(run("run " + kStudy + " --out s" + sweep).code, 4);
  EXPECT_EQ(read_csv(dir_ / "s/ensemble.csv").at("status"), std::vector<std::string>(2, "failed"));
  const Result again = run("run " + kStudy + " --out s" + sweep);
  EXPECT_NE(again.err.find("2 of 2 sweep points failed"), std::string::npos) << again.err;  // both ran again
}

// The same for a fit that fails while it runs (exit 4): it was not caught, so the run's file was
// never committed and a DEM run's measurements were left only in its checkpoint.
TEST_F(Cli, AFitThatDoesNotConvergeKeepsTheRunsMeasurements) {
  const Result r = run("run " + kStudy + " --set 'fits.0={type = \"relaxation_sequence\", max_iterations = 1, rtol = 1e-6}' "
                       "--set frame_interval=0.05 --out one --no-plot -q");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("relaxation_sequence: the fit did not converge"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("note: the run's measurements are saved in one/run.h5"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "one/run.h5"));
  const vibroheap::InputFile in(dir_ / "one/run.h5");
  EXPECT_TRUE(in.exists("/profiles/h_ndt/value"));
  EXPECT_TRUE(in.exists("/analysis/h_ndt"));
  EXPECT_NE(in.string_attribute("/fits", "failed").find("did not converge"), std::string::npos);
}

// Rebuilding vibroheap while a sweep runs replaced the executable file; every point started after
// that failed with exit 127 (the sweep exec'd the path of a deleted file). Points run the sweep's
// own image now, whatever happens to the file.
TEST_F(Cli, ASweepWhoseExecutableIsRemovedMidRunStillRunsEveryPoint) {
  fs::copy_file(VIBROHEAP_BINARY, dir_ / "vh");
  fs::permissions(dir_ / "vh", fs::perms::owner_all);
  write("sweep.sh", "./vh run " + kStudy + " --out s --sweep laws.0.efficiency=0.05,0.06,0.07 --jobs 1 --no-plot -q >out.txt 2>err.txt &\n"
                    "pid=$!\nwhile [ ! -d s/points ]; do sleep 0.02; done\nrm vh\nwait $pid\necho $? > rc.txt\n");
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && bash sweep.sh").c_str()), 0);
  EXPECT_EQ(slurp(dir_ / "rc.txt"), "0\n") << slurp(dir_ / "err.txt");
  EXPECT_FALSE(fs::exists(dir_ / "vh"));
  EXPECT_EQ(read_csv(dir_ / "s/ensemble.csv").at("status"), std::vector<std::string>(3, "done"));
}

TEST_F(Cli, ASweepKilledWhileTwoPointsRunFinishesOnRerunWithoutRerunningFinishedPoints) {
  // Four short DEM points, two at a time; the sweep is killed with SIGKILL once two points have
  // finished and the next two run. Its points get SIGTERM from the kernel and checkpoint.
  write("dem.toml", "type = \"dem_heap\"\ndimension = \"2\"\nradius = 8.0\nsettle_time = 40.0\nvibration_time = 3.0\n"
                    "snapshot_interval = 0.5\npositions = [2.0, 4.0, 6.0]\ncheckpoint_steps = 2000\n"
                    "[excitation]\ntype = \"sinusoidal\"\nramp_time = 0.05\n[sweep]\nseeds = 4\n");
  const std::string command = "cd '" + dir_.string() + "' && exec '" VIBROHEAP_BINARY "' run dem.toml --out s --jobs 2 --threads 1 --no-plot -q";
  const pid_t sweep = fork();
  if (sweep == 0) {
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  auto finished = [&] {
    std::set<std::string> names;
    if (fs::exists(dir_ / "s/points"))
      for (const auto& e : fs::directory_iterator(dir_ / "s/points"))
        if (fs::exists(e.path() / "run.h5")) names.insert(e.path().filename().string());
    return names;
  };
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (finished().size() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  // The next two points are under way once each has written a checkpoint (every 2000 steps): no
  // fixed delay, so a slow or busy machine only makes the test wait longer.
  auto checkpointed = [&] {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "s/points"))
      n += fs::exists(e.path() / "checkpoint.h5") && !fs::exists(e.path() / "run.h5");
    return n;
  };
  while (checkpointed() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto done_before = finished();
  ASSERT_EQ(done_before.size(), 2u);
  kill(sweep, SIGKILL);
  int status = 0;
  waitpid(sweep, &status, 0);
  std::map<std::string, fs::file_time_type> times;
  for (const auto& n : done_before) times[n] = fs::last_write_time(dir_ / "s/points" / n / "run.h5");
  // No wait here: the orphaned points hold their locks while they checkpoint, and the rerun waits for them.
  const Result r = run("run dem.toml --out s --jobs 2 --threads 1 --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("sweep: 4 points, 2 finished earlier"), std::string::npos) << r.err;
  EXPECT_EQ(finished().size(), 4u);
  for (const auto& [n, t] : times) EXPECT_EQ(fs::last_write_time(dir_ / "s/points" / n / "run.h5"), t) << n << " was run again";
  int resumed = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "s/points"))
    resumed += slurp(e.path() / "point.json").find("\"resume\"") != std::string::npos;
  EXPECT_EQ(resumed, 2) << "the interrupted points continue from their checkpoints";
  EXPECT_EQ(read_csv(dir_ / "s/ensemble.csv").at("seed"), (std::vector<std::string>{"1", "2", "3", "4"}));
}

TEST_F(Cli, EnsembleFitsPoolPointsOrCombineTheirResultsAndRefuseWhatDoesNotPool) {
  // Two identical points: the pooled NDT fit of both analysis tables is the fit of one; aggregate
  // of their c has σ = 0 … so three points with two efficiencies, then pool only where v_vib agrees.
  write("pool.toml", "type = \"continuum_relaxation\"\nframe_interval = 0.02\noutput_times = [0.0, 5.0]\n"
                     "[[laws]]\ntype = \"ndt\"\n[analysis]\ntype = \"profile_analysis\"\nsurface_velocity = false\n"
                     "[[fits]]\ntype = \"ndt\"\nfix_friction = false\nmissing = \"drop\"\n"
                     "[sweep]\n\"laws.0.efficiency\" = [0.068, 0.068, 0.05]\n"
                     "[[ensemble_fits]]\nname = \"pooled\"\ntype = \"ndt\"\npool = \"h_ndt\"\nfix_friction = false\nmissing = \"drop\"\n"
                     "[[ensemble_fits]]\nname = \"spread\"\ntype = \"aggregate\"\ncolumns = {efficiency = \"fits/h_ndt/ndt/efficiency\"}\n"
                     "[[ensemble_figures]]\nname = \"c\"\nx = \"laws.0.efficiency\"\ny = \"fits/h_ndt/ndt/efficiency\"\n"
                     "reference = {value = 0.068, sigma = 0.014, label = \"thesis (3.9)\"}\nfit = \"spread\"\n");
  const Result r = run("run pool.toml --out p --no-plot -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const vibroheap::InputFile e(dir_ / "p/ensemble.h5");
  const auto each = e.read_reals("/results/fits/h_ndt/ndt/efficiency");
  ASSERT_EQ(each.size(), 3u);
  EXPECT_EQ(each[0], each[1]);
  const auto spread = e.read_reals("/fits/spread/aggregate/value");
  EXPECT_NEAR(spread[0], (each[0] + each[1] + each[2]) / 3, 1e-15);
  const auto pooled = e.read_reals("/fits/pooled/ndt/value");
  EXPECT_GT(pooled[0], each[2]);
  EXPECT_LT(pooled[0], each[0]) << "the pooled fit lies between the points' own fits";
  EXPECT_EQ(e.read_reals("/ensemble_figures/c/x"), (std::vector<double>{0.05, 0.068}));
  EXPECT_EQ(e.read_reals("/ensemble_figures/c/count"), (std::vector<double>{1, 2}));
  EXPECT_TRUE(e.exists("/ensemble_figures/c/reference_0/sigma"));
  // Pooling points that differ in v_vib is refused; so is a column the table does not have.
  const Result bad = run("run pool.toml --out q --sweep excitation.amplitude=0.04,0.05 --no-plot -q");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("the pooled points differ in vibration_velocity"), std::string::npos) << bad.err;
  write("col.toml", "type = \"continuum_relaxation\"\n[[laws]]\ntype = \"ndt\"\n[sweep]\n\"laws.0.efficiency\" = [0.05, 0.068]\n"
                    "[[ensemble_fits]]\ntype = \"aggregate\"\ncolumns = {efficiency = \"fits/h_ndt/ndt/eficiency\"}\n");
  const Result col = run("run col.toml --out c --no-plot -q");
  EXPECT_EQ(col.code, 2);
  EXPECT_NE(col.err.find("the results table has no numeric column 'fits/h_ndt/ndt/eficiency'"), std::string::npos) << col.err;
}

TEST_F(Cli, AContinuumStudyStartsFromAnyProfileOfARunFile) {
  ASSERT_EQ(run("run " + kStudy + " --out source --no-plot -q").code, 0);
  write("restart.toml", "type = \"continuum_relaxation\"\noutput_times = [0.0, 0.5]\n[[laws]]\ntype = \"ndt\"\n"
                        "[initial]\ntype = \"profile_file\"\nfile = \"source/run.h5\"\ngroup = \"/profiles/h_ndt_shear_band\"\ntime = 2.0\n");
  ASSERT_EQ(run("run restart.toml --out restarted --no-plot -q").code, 0);
  const vibroheap::InputFile source(dir_ / "source/run.h5"), restarted(dir_ / "restarted/run.h5");
  const auto times = source.read_reals("/profiles/h_ndt_shear_band/time");
  const auto row = static_cast<std::size_t>(std::find(times.begin(), times.end(), 2.0) - times.begin());
  ASSERT_LT(row, times.size());
  const auto all = source.read_reals("/profiles/h_ndt_shear_band/value"), start = restarted.read_reals("/profiles/h/value");
  const std::size_t cells = source.read_reals("/profiles/h/r").size();
  for (std::size_t i = 0; i < cells; ++i) EXPECT_EQ(start[i], all[row * cells + i]) << "cell " << i;
  write("wrong.toml", "type = \"continuum_relaxation\"\n[initial]\ntype = \"profile_file\"\nfile = \"source/run.h5\"\n"
                      "group = \"/profiles/h_roering\"\n");
  const Result r = run("run wrong.toml --out w --no-plot -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("has no profile sequence /profiles/h_roering ({time, r, value})"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("profiles in this file: /profiles/h, /profiles/h_ndt, /profiles/h_ndt_shear_band"), std::string::npos) << r.err;
}

}  // namespace
