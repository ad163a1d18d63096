// Requirement (issue 36): a study file, run directory, checkpoint, sweep directory or dump from
// someone else is data, never code (docs/errors.md, "Security"). One test per class of defect the
// second hostile round found: code run from data, writes outside --out, sweeps that reuse results
// of other parameters, races, garbage from imports, hangs, and the small broken promises. Tests
// that need `lmp` skip where it is missing; the others use a stand-in `lmp` script.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <thread>

#include "cli_fixture.hpp"

namespace vibroheap::testing {
namespace {

const std::string kSmallRelax = "'" VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml' --set cell_size=2.0 "
                                "--set 'output_times=[0.0, 0.5, 1.0]'";
const std::string kReduced = kReducedDemHeap2d + " --no-plot --quiet";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
bool have_lammps() { return std::system("command -v lmp >/dev/null 2>&1") == 0; }

class Security : public Cli {
 protected:
  // Runs a Python snippet (h5py) in the test directory; true when it succeeded.
  bool python(const std::string& script) {
    write("snippet.py", script);
    return std::system(("cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' snippet.py").c_str()) == 0;
  }
  // An executable stand-in for lmp that runs `body` (sh).
  void stand_in(const std::string& name, const std::string& body) {
    write(name, "#!/bin/sh\n" + body);
    fs::permissions(dir_ / name, fs::perms::owner_all);
  }
  std::string csv_column(const std::string& file, const std::string& column) {
    std::istringstream in(slurp(dir_ / file));
    std::vector<std::string> header;
    std::string cells, line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> row{""};  // cells split at commas outside "quotes"
      bool quoted = false;
      for (const char c : line) {
        if (c == '"') quoted = !quoted;
        else if (c == ',' && !quoted) row.emplace_back();
        else row.back() += c;
      }
      if (header.empty()) {
        header = row;
        continue;
      }
      for (std::size_t i = 0; i < header.size() && i < row.size(); ++i)
        if (header[i] == column) cells += (cells.empty() ? "" : " ") + row[i];
    }
    return cells;
  }
};

// ---------------------------------------------------------------- code run from data

TEST_F(Security, AStudyPathCannotAddALineToTheLammpsDeckOrDataFile) {
  // Was: a directory name with a newline put `shell touch PWNED` on a line of its own.
  const fs::path evil = dir_ / "x\nshell touch PWNED\n#";
  fs::create_directories(evil);
  fs::copy_file(VIBROHEAP_SOURCE_DIR "/studies/dem_heap_2d/study.toml", evil / "study.toml");
  const std::string study = "'x\nshell touch PWNED\n#/study.toml'";
  const std::string reduced = kReduced.substr(kReduced.find("' ") + 2);  // the reduced heap's --set, on this study
  const Result r = run("export lammps " + study + " " + reduced.substr(0, reduced.find(" --no-plot")) + " --out e");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* file : {"e/lammps/in.vibroheap", "e/lammps/heap.data"}) {
    std::istringstream lines(slurp(dir_ / file));
    for (std::string line; std::getline(lines, line);) EXPECT_NE(line.rfind("shell", 0), 0u) << file << ": " << line;
  }
  EXPECT_TRUE(contains(slurp(dir_ / "e/lammps/in.vibroheap"), "x?shell touch PWNED?#/study.toml"));
  EXPECT_TRUE(contains(slurp(dir_ / "e/lammps/heap.data").substr(0, 200), "grains of x?shell touch PWNED?#/study.toml, lengths in d\n"));
  if (have_lammps()) {  // and LAMMPS itself runs the deck without a shell command
    const Result ran = run("run " + study + " " + reduced + " --engine lammps --out ran");
    EXPECT_EQ(ran.code, 0) << ran.err;
    EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
    EXPECT_FALSE(fs::exists(dir_ / "ran/lammps/PWNED"));
  }
}

TEST_F(Security, ResumeRunsNeitherTheLauncherNorTheDeckItFindsInTheRunDirectory) {
  // A stand-in lmp that leaves a restart and fails, so the run stops with its checkpoint; then the
  // checkpoint's launcher and the deck are replaced by a collaborator's commands.
  stand_in("first_lmp", "touch vibrate.a.restart\necho 'ERROR: stand-in stops here'\nexit 1\n");
  const Result first = run_with("VIBROHEAP_LMP=./first_lmp", "run " + kReduced + " --engine lammps --out shared");
  ASSERT_EQ(first.code, 4) << first.err;
  EXPECT_TRUE(contains(first.err, "continue with vibroheap resume shared")) << first.err;
  ASSERT_TRUE(python("import h5py\nwith h5py.File('shared/checkpoint.h5', 'r+') as f:\n"
                     "    f['study/texts'].attrs['launcher'] = 'sh -c \"touch PWNED_LAUNCHER\" #'\n"));
  write("shared/lammps/in.vibroheap", "shell touch PWNED_DECK\n");
  // The stand-in for the resumed run records how it was started and what deck it was given.
  stand_in("second_lmp", "echo \"$0 $*\" > ../../argv.txt\ncp in.vibroheap ../../deck_seen.txt\necho 'ERROR: stand-in stops here'\nexit 1\n");
  const Result resumed = run_with("VIBROHEAP_LMP=" + (dir_ / "second_lmp").string(), "resume shared --quiet --no-plot");
  EXPECT_EQ(resumed.code, 4) << resumed.err;
  EXPECT_FALSE(fs::exists(dir_ / "PWNED_LAUNCHER"));
  EXPECT_FALSE(fs::exists(dir_ / "shared/lammps/PWNED_LAUNCHER"));
  EXPECT_TRUE(contains(resumed.err, "the run started with --np 1 --launcher 'sh -c ?touch PWNED_LAUNCHER? #'")) << resumed.err;
  EXPECT_TRUE(contains(resumed.err, "is not the deck of this run's study; writing the study's deck again")) << resumed.err;
  const std::string argv = slurp(dir_ / "argv.txt");
  EXPECT_EQ(argv.find("sh -c"), std::string::npos) << argv;
  EXPECT_TRUE(contains(argv, "second_lmp -in in.vibroheap")) << argv;
  const std::string deck = slurp(dir_ / "deck_seen.txt");
  EXPECT_FALSE(contains(deck, "PWNED_DECK")) << "the deck LAMMPS ran is the study's";
  EXPECT_TRUE(contains(deck, "pair_style     granular"));
  // A link planted where LAMMPS will write its next output: refused before LAMMPS starts.
  write("precious.txt", "precious\n");
  fs::create_symlink(dir_ / "precious.txt", dir_ / "shared/lammps/profiles.2.dump");
  const Result linked = run_with("VIBROHEAP_LMP=" + (dir_ / "second_lmp").string(), "resume shared --quiet --no-plot");
  EXPECT_EQ(linked.code, 5) << linked.err;
  EXPECT_TRUE(contains(linked.err, "profiles.2.dump' is a symbolic link")) << linked.err;
  EXPECT_EQ(slurp(dir_ / "precious.txt"), "precious\n");
}

// ---------------------------------------------------------------- writing outside --out

TEST_F(Security, FigureAndCsvNamesFromAStudyStayInsideTheOutputDirectory) {
  for (const std::string name : {"../../x", "/", "/tmp/y", ".hidden", "a\nb"}) {
    write("s.toml", "type = \"continuum_relaxation\"\ncell_size = 2.0\noutput_times = [0.0, 0.5, 1.0]\n[sweep]\nexcitation.amplitude = [0.04]\n"
                    "[[ensemble_figures]]\nname = \"" + std::string(name == "a\nb" ? "a\\nb" : name) + "\"\nx = \"excitation.amplitude\"\n"
                    "y = \"fits/h_ndt/ndt/efficiency\"\n");
    const Result r = run("run s.toml --out sw --no-plot -q");
    EXPECT_EQ(r.code, 2) << name << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "ensemble_figures.name")) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "sw" / "points")) << "refused before any point runs";
  }
  // A study's CSV is a name in --out; a path is refused, and nothing outside is replaced.
  write("keep.csv", "precious\n");
  for (const std::string& csv : std::vector<std::string>{"../keep.csv", (dir_ / "keep.csv").string(), "sub/x.csv"}) {
    write("p.toml", "type = \"synthetic_profiler\"\nduration = 0.1\ncell_size = 0.5\ncsv = \"" + csv + "\"\n");
    const Result r = run("run p.toml --out gen --quiet --no-plot");
    EXPECT_EQ(r.code, 2) << csv << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "csv = \"")) << r.err;
  }
  EXPECT_EQ(slurp(dir_ / "keep.csv"), "precious\n");
}

TEST_F(Security, ATamperedFigureSpecDrawsNothingOutsideTheRunDirectory) {
  ASSERT_EQ(run("run " + kSmallRelax + " --out r --no-plot -q").code, 0);
  ASSERT_TRUE(python("import h5py, json\nwith h5py.File('r/run.h5', 'r+') as f:\n"
                     "    spec = json.loads(f['figures'].attrs['spec'])\n    spec[0]['name'] = '../../escaped'\n"
                     "    f['figures'].attrs['spec'] = json.dumps(spec)\n"));
  const Result r = run("plot r");
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "not a plain file name")) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "escaped.png"));
  EXPECT_FALSE(fs::exists(dir_.parent_path() / "escaped.png"));
}

TEST_F(Security, LinksAndPipesPlantedInARunDirectoryLeadNowhere) {
  ASSERT_EQ(run("run " + kSmallRelax + " --out r --no-plot -q").code, 0);
  fs::create_directories(dir_ / "elsewhere");
  // A figures folder that is a link: nothing is drawn through it.
  fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "r/figures");
  Result r = run("plot r");
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "is a symbolic link")) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "elsewhere"));
  // A figure file that is a link to a file outside: the link is replaced, the file is not.
  fs::remove(dir_ / "r/figures");
  fs::create_directories(dir_ / "r/figures");
  write("elsewhere/precious.txt", "precious\n");
  fs::create_symlink(dir_ / "elsewhere/precious.txt", dir_ / "r/figures/profiles.png");
  r = run("plot r");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(slurp(dir_ / "elsewhere/precious.txt"), "precious\n");
  EXPECT_FALSE(fs::is_symlink(dir_ / "r/figures/profiles.png"));
  // A sweep record or point record that is a pipe: refused, not waited on.
  ASSERT_EQ(run("run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05 --no-plot -q").code, 0);
  fs::remove(dir_ / "sw/points/000-excitation.amplitude=0.04/point.json");
  ASSERT_EQ(::mkfifo((dir_ / "sw/points/000-excitation.amplitude=0.04/point.json").c_str(), 0644), 0);
  r = run("collect sw --no-plot");
  EXPECT_EQ(r.code, 0) << r.err;
  fs::remove(dir_ / "sw/sweep.json");
  ASSERT_EQ(::mkfifo((dir_ / "sw/sweep.json").c_str(), 0644), 0);
  r = run("collect sw --no-plot");
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(contains(r.err, "not a regular file")) << r.err;
}

// ---------------------------------------------------------------- sweeps that return the wrong numbers

TEST_F(Security, ARerunWithOtherParametersNeverReusesTheOldPoints) {
  const std::string sweep = "run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05 --no-plot -q";
  ASSERT_EQ(run(sweep).code, 0);
  // Was: "2 finished earlier" and the old results under the new parameters, exit 0.
  Result r = run(sweep + " --set laws.0.efficiency=0.09");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "holds a different sweep")) << r.err;
  EXPECT_TRUE(contains(r.err, "--set: [")) << r.err;
  write("edited.toml", slurp(VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml") + "\n# edited\n");
  r = run("run edited.toml --set cell_size=2.0 --set 'output_times=[0.0, 0.5, 1.0]' --out sw --sweep excitation.amplitude=0.04,0.05 --no-plot -q");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "the study file's text")) << r.err;
  // --overwrite reruns the points whose parameters changed: the table holds the new law's fits.
  const std::string before = csv_column("sw/ensemble.csv", "fits/h_ndt/ndt/efficiency");
  r = run(sweep + " --set laws.0.efficiency=0.09 --overwrite");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string after = csv_column("sw/ensemble.csv", "fits/h_ndt/ndt/efficiency");
  EXPECT_NE(before, after);
  EXPECT_EQ(after.substr(0, 4), "0.09") << after;
  EXPECT_TRUE(contains(slurp(dir_ / "sw/points/000-excitation.amplitude=0.04/point.json"), "\"fingerprint\""));
}

TEST_F(Security, CollectTakesOnlyRunFilesMadeWithTheirPointsParameters) {
  ASSERT_EQ(run("run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05,0.06 --no-plot -q").code, 0);
  // A deleted run file, and another point's run file copied into a point: neither passes as done.
  fs::remove(dir_ / "sw/points/000-excitation.amplitude=0.04/run.h5");
  fs::copy_file(dir_ / "sw/points/001-excitation.amplitude=0.05/run.h5", dir_ / "sw/points/002-excitation.amplitude=0.06/run.h5",
                fs::copy_options::overwrite_existing);
  const Result r = run("collect sw --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(csv_column("sw/ensemble.csv", "status"), "missing done mismatch");
  EXPECT_TRUE(contains(r.err, "excitation.amplitude = 0.06 here, 0.05 there")) << r.err;
  // A rerun refuses the stale point with what differs, and reruns it with --overwrite.
  Result again = run("run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05,0.06 --no-plot -q");
  EXPECT_EQ(again.code, 2) << again.err;
  EXPECT_TRUE(contains(again.err, "002-excitation.amplitude=0.06: excitation.amplitude = 0.06 here, 0.05 there")) << again.err;
  again = run("run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05,0.06 --no-plot -q --overwrite");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(csv_column("sw/ensemble.csv", "status"), "done done done");
}

TEST_F(Security, TheEngineOfASweepReachesEveryPoint) {
  // Was: `run SWEEP --engine lammps --np N` ran every point on vibroheap's own engine.
  stand_in("fake_lmp", "echo 'ERROR: stand-in stops here'\nexit 1\n");
  const Result r = run_with("VIBROHEAP_LMP=" + (dir_ / "fake_lmp").string(),
                            "run " + kReduced + " --out sw --sweep seed=1,2 --engine lammps --np 2 --launcher env");
  EXPECT_EQ(r.code, 4) << r.err;
  const std::string record = slurp(dir_ / "sw/points/000-seed=1/point.json");
  EXPECT_TRUE(contains(record, "\"--engine\",\n    \"lammps\",\n    \"--np\",\n    \"2\",\n    \"--launcher\",\n    \"env\"")) << record;
  EXPECT_TRUE(contains(slurp(dir_ / "sw/points/001-seed=2/log.txt"), "LAMMPS stopped: ERROR: stand-in stops here"));
  EXPECT_TRUE(contains(slurp(dir_ / "sw/sweep.json"), "\"engine\": \"lammps\""));
}

TEST_F(Security, SweepingTheFitsTableCollectsAndNoPointFinishedIsSaidPlainly) {
  // Was: `cannot create group '/results/fits/...'` (the swept key's column against the fits' columns).
  const Result r = run("run " + kSmallRelax + " --out sw --no-plot -q --sweep "
                       "'fits=[{type = \"ndt\"}],[{type = \"ndt\", fix_friction = true, friction = 0.45}]'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(csv_column("sw/ensemble.csv", "status"), "done done");
  EXPECT_TRUE(contains(slurp(dir_ / "sw/ensemble.csv"), ",sweep/fits,")) << slurp(dir_ / "sw/ensemble.csv");
  // Was: a figure's x/y blamed when no point had finished.
  const Result none = run("run " + kSmallRelax + " --out one --no-plot -q --sweep excitation.amplitude=0.04 --shard 1/2");
  ASSERT_EQ(none.code, 0) << none.err;
  const Result c = run("collect one --no-plot");
  EXPECT_EQ(c.code, 2) << c.err;
  EXPECT_TRUE(contains(c.err, "no point of the sweep in 'one' has finished (1 missing)")) << c.err;
}

// ---------------------------------------------------------------- races

TEST_F(Security, ShardsStartedAtOnceAndRunsIntoOneDirectoryDoNotCollide) {
  // Was: shards started together (a SLURM array) failed with exit 5 on one temporary file name.
  for (int attempt = 0; attempt < 3; ++attempt) {
    const std::string out = "sh" + std::to_string(attempt);
    const std::string base = "'" VIBROHEAP_BINARY "' run " + kSmallRelax + " --out " + out + " --sweep excitation.amplitude=0.04,0.05,0.06,0.07 --no-plot -q";
    std::string cmd = "cd '" + dir_.string() + "' && (";
    for (int s = 0; s < 4; ++s) cmd += "(" + base + " --shard " + std::to_string(s) + "/4 || echo FAILED " + std::to_string(s) + ") & ";
    cmd += "wait) >shards.err 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_FALSE(contains(slurp(dir_ / "shards.err"), "error") || contains(slurp(dir_ / "shards.err"), "FAILED")) << slurp(dir_ / "shards.err");
    const Result c = run("collect " + out + " --no-plot");
    ASSERT_EQ(c.code, 0) << c.err;
    EXPECT_EQ(csv_column(out + "/ensemble.csv", "status"), "done done done done");
  }
  // A second vibroheap writing into a directory held by a running one is refused at once.
  fs::create_directories(dir_ / "busy");
  const int fd = ::open((dir_ / "busy/.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const Result r = run("run " + kSmallRelax + " --out busy --no-plot -q");
  ::close(fd);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "another vibroheap is writing into 'busy'")) << r.err;
  expect_no_output("busy");
}

// ---------------------------------------------------------------- garbage stored from imports

TEST_F(Security, ImportRefusesGrainsNoHeapHas) {
  auto dump = [](const std::string& radius, const std::string& y) {
    std::ostringstream d;
    d << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n3\nITEM: BOX BOUNDS ff ff pp\n-10 10\n-4 10\n-0.5 0.5\nITEM: ATOMS id type x y radius\n"
      << "1 2 -1 0 0.5\n2 2 1 0 0.5\n3 1 0 " << y << " " << radius << "\n";
    return d.str();
  };
  const std::map<std::string, std::string> bad{{"nan radius", dump("nan", "1")},       {"negative radius", dump("-0.5", "1")},
                                               {"zero radius", dump("0", "1")},         {"huge radius", dump("1e300", "1")},
                                               {"coordinate 1e300", dump("0.5", "1e300")}, {"nan coordinate", dump("0.5", "nan")}};
  for (const auto& [what, text] : bad) {
    write("bad.dump", text);
    const Result r = run("import lammps bad.dump --out imp --no-plot --quiet");
    EXPECT_EQ(r.code, 5) << what << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "bad.dump:12:")) << what << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "imp/run.h5")) << what;
    // initial_state reads dumps through the same reader and refuses the same grains.
    const Result s = run("run " + kReduced + " --set 'initial_state=\"" + (dir_ / "bad.dump").string() + "\"' --out st");
    EXPECT_EQ(s.code, 5) << what << "\n" << s.err;
    EXPECT_TRUE(contains(s.err, "bad.dump:12:")) << what << "\n" << s.err;
  }
}

TEST_F(Security, AProfileFileRunWithDecreasingRIsRefused) {
  ASSERT_TRUE(python("import h5py, numpy as np\nwith h5py.File('p.h5', 'w') as f:\n"
                     "    g = f.create_group('profiles/h'); g.attrs['geometry'] = 'axisymmetric'\n"
                     "    g['time'] = [0.0]; g['r'] = [0.03, 0.02, 0.01]; g['value'] = [[0.001, 0.002, 0.003]]\n"));
  write("s.toml", "type = \"continuum_relaxation\"\ncell_size = 2.0\noutput_times = [0.0, 0.5]\n[initial]\ntype = \"profile_file\"\nfile = \"p.h5\"\n");
  const Result r = run("validate s.toml");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "r must increase")) << r.err;
}

// ---------------------------------------------------------------- hangs and memory

TEST_F(Security, ReadersRefuseDevicesPipesAndFilesWithoutLines) {
  // Was: `import lammps /dev/zero` (or a FIFO) spun for ever and ignored SIGTERM.
  ASSERT_EQ(::mkfifo((dir_ / "fifo").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((dir_ / "fifo.h5").c_str(), 0644), 0);
  write("one_line.dump", std::string(3 << 20, 'a'));
  // Every reader: study files, lab and table CSVs, run files.
  for (const std::string command : {"validate fifo", "validate /dev/zero", "analyze fifo --out a", "fit ndt fifo --out f",
                                    "analyze fifo.h5 --out a", "export csv /dev/zero /profiles/h"}) {
    const Result r = run(command);
    EXPECT_EQ(r.code, 5) << command << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, "not a regular file")) << command << "\n" << r.err;
  }
  for (const std::string input : {"/dev/zero", "fifo", "one_line.dump", "."}) {
    const auto started = std::chrono::steady_clock::now();
    const Result r = run("import lammps " + input + " --out imp --no-plot --quiet");
    EXPECT_EQ(r.code, 5) << input << "\n" << r.err;
    EXPECT_TRUE(contains(r.err, input == "one_line.dump" ? "longer than" : "not a regular file")) << input << "\n" << r.err;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 20.0) << input;
  }
}

TEST_F(Security, HugeSweepsAndDatasetClaimsAreRefusedBeforeAllocating) {
  // A million points: refused in well under a second with its size (was: ~57 GB before anything ran).
  write("s.toml", "type = \"continuum_relaxation\"\n[sweep]\nradius = [" + [] {
    std::string v;
    for (int i = 0; i < 1000; ++i) v += (i ? ", " : "") + std::to_string(30 + i);
    return v;
  }() + "]\nseeds = 1000\n");
  const auto started = std::chrono::steady_clock::now();
  const Result r = run("validate s.toml");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "the sweep has 1e+06 points (1000 (radius) × 1000 seeds); one sweep directory holds at most 100000")) << r.err;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(), 10.0);
  // A run file whose profile dataset claims 20 GB that it does not hold.
  ASSERT_TRUE(python("import h5py\nwith h5py.File('claims.h5', 'w') as f:\n"
                     "    g = f.create_group('profiles/h'); g.attrs['geometry'] = 'planar'\n"
                     "    g['time'] = [0.0, 1.0]; g['r'] = [0.0, 1.0]\n"
                     "    g.create_dataset('value', shape=(50000, 50000), dtype='f8')\n"));
  const Result claim = run("analyze claims.h5 --out a --no-plot");
  EXPECT_EQ(claim.code, 5) << claim.err;
  EXPECT_TRUE(contains(claim.err, "claims 2500000000 values")) << claim.err;
}

// ---------------------------------------------------------------- small broken promises

TEST_F(Security, SmallPromisesHold) {
  ASSERT_EQ(run("run " + kSmallRelax + " --out r --no-plot -q").code, 0);
  Result r = run("export csv r/run.h5 /");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "give one group of the file, not its root")) << r.err;
  EXPECT_FALSE(contains(r.err, "internal"));
  for (const std::string shard : {"0/-1", "-1/2", "0/0", "2/2", "+0/2"}) {
    r = run("run " + kSmallRelax + " --out sw --sweep excitation.amplitude=0.04,0.05 --shard " + shard + " -q");
    EXPECT_EQ(r.code, 2) << shard << "\n" << r.err;
  }
  for (const std::string until : {"nan", "inf", "-1", "0"}) {
    r = run("resume r --until " + until);
    EXPECT_EQ(r.code, 2) << until << "\n" << r.err;
  }
}

TEST_F(Security, UnexpectedLammpsOutputAndAKilledLammpsAreToldPlainly) {
  // Lines that look like the deck's own, and a LAMMPS killed by a signal.
  stand_in("odd_lmp", "echo 'vibroheap phase'\necho 'vibroheap phase vibrate many'\necho 'vibroheap phase settle 1e400'\n"
                      "echo '1 2 3 4 5 nan'\nkill -9 $$\n");
  const Result r = run_with("VIBROHEAP_LMP=./odd_lmp", "run " + kReduced + " --engine lammps --out odd");
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_FALSE(contains(r.err, "internal")) << r.err;
  EXPECT_TRUE(contains(r.err, "LAMMPS exited with status 137")) << r.err;
  EXPECT_TRUE(contains(r.err, "continue with vibroheap resume odd")) << r.err;
}

TEST_F(Security, ResumeUntilLengthensAFinishedLammpsRun) {
  if (!have_lammps()) GTEST_SKIP() << "lmp is not installed";
  // Was: /parameters rewritten, LAMMPS never run again, exit 0.
  ASSERT_EQ(run("run " + kReduced + " --engine lammps --out l").code, 0);
  const Result r = run("resume l --until 0.15 --quiet --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(contains(r.err, "lengthening the finished LAMMPS run")) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "l/lammps/log.1.lammps"));
  ASSERT_TRUE(python("import h5py\nt = h5py.File('l/run.h5')['profiles/h/time'][:]\nassert abs(t[-1] - 0.15) < 1e-3, t[-1]\n"));
}

}  // namespace
}  // namespace vibroheap::testing
