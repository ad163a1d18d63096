// Issue 16: `run --engine lammps` writes the run file vibroheap's own engine writes, is interrupted
// into a restart that `resume` finishes, `import lammps` measures a dump of known grains, and each
// refusal says what cannot be exported and why. Tests that need `lmp` skip where it is missing.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "cli_fixture.hpp"

namespace vibroheap::testing {
namespace {

const std::string kStudy = "'" VIBROHEAP_SOURCE_DIR "/studies/dem_heap_2d/study.toml'";
const std::string kReduced = kReducedDemHeap2d + " --no-plot --quiet";

bool have_lammps() { return std::system("command -v lmp >/dev/null 2>&1") == 0; }
#define REQUIRE_LAMMPS() \
  if (!have_lammps()) GTEST_SKIP() << "lmp is not installed (apt-get install lammps openmpi-bin; bash scripts/setup.sh does this)"

class LammpsEngine : public Cli {
 protected:
  std::string datasets(const std::string& file) {
    const std::string cmd = "'" VIBROHEAP_TEST_PYTHON "' '" VIBROHEAP_SOURCE_DIR "/tests/cli/h5_datasets.py' '" + (dir_ / file).string() +
                            "' > '" + (dir_ / "datasets.txt").string() + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    return slurp(dir_ / "datasets.txt");
  }
};

TEST_F(LammpsEngine, RunWritesTheDatasetsOfVibroheapsOwnEngine) {
  REQUIRE_LAMMPS();
  ASSERT_EQ(run("run " + kReduced + " --out own").code, 0);
  const Result r = run("run " + kReduced + " --engine lammps --out lammps");
  ASSERT_EQ(r.code, 0) << r.err;
  std::string lammps = datasets("lammps/run.h5"), own = datasets("own/run.h5");
  EXPECT_NE(lammps.find("profiles/h/value 2"), std::string::npos);
  EXPECT_NE(lammps.find("fits/h/ndt"), std::string::npos) << "the study's [analysis] and [[fits]] run on the LAMMPS run";
  EXPECT_EQ(lammps, own);
  EXPECT_TRUE(fs::exists(dir_ / "lammps/lammps/in.vibroheap"));
}

TEST_F(LammpsEngine, InterruptWritesARestartAndResumeFinishes) {
  REQUIRE_LAMMPS();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const std::string cmd = "cd '" + dir_.string() + "' && exec '" VIBROHEAP_BINARY "' run " + kReduced +
                            " --set vibration_time=0.5 --engine lammps --out stopped >stopped.out 2>stopped.err";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // (μ fixed: a resumed LAMMPS run is not bitwise the uninterrupted one, and this tiny heap's
  // two-parameter fit need not converge on every such run.) Once LAMMPS vibrates, Ctrl-C (SIGINT to the process group vibroheap leads).
  for (int i = 0; i < 600 && slurp(dir_ / "stopped/lammps/log.0.lammps").find("vibroheap phase vibrate") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(-pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = slurp(dir_ / "stopped.err");
  EXPECT_NE(err.find("continue with: vibroheap resume stopped"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir_ / "stopped/lammps/vibrate.restart")) << err;
  EXPECT_FALSE(fs::exists(dir_ / "stopped/run.h5"));
  const Result resumed = run("resume stopped --quiet --no-plot");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_TRUE(fs::exists(dir_ / "stopped/lammps/log.1.lammps"));
  EXPECT_NE(datasets("stopped/run.h5").find("observables/power_ratio/value 1"), std::string::npos);
}

// Three layers of d = 1 grains on a base of R = 10 d: the top of the highest grain is 3 d above
// the base's top everywhere, so h = 1.5 mm away from the rim (where the 5 d average sees zeros).
TEST_F(LammpsEngine, ImportOfAKnownConfigurationGivesItsProfile) {
  std::ostringstream dump;
  for (int frame = 0; frame < 2; ++frame) {
    std::ostringstream atoms;
    int n = 0;
    for (int i = 0; i < 20; ++i) atoms << ++n << " 2 " << -9.5 + i << " 0 0.5\n";
    for (int layer = 1; layer <= 3; ++layer)
      for (int i = 0; i < 20; ++i) atoms << ++n << " 1 " << -9.5 + i << " " << layer << " 0.5\n";
    dump << "ITEM: TIME\n" << frame * 0.5 << "\nITEM: TIMESTEP\n" << frame * 1000 << "\nITEM: NUMBER OF ATOMS\n" << n
         << "\nITEM: BOX BOUNDS ff ff pp\n-10 10\n-4 10\n-0.5 0.5\nITEM: ATOMS id type x y radius\n" << atoms.str();
  }
  write("layer.dump", dump.str());
  ASSERT_EQ(std::system(("gzip -k '" + (dir_ / "layer.dump").string() + "'").c_str()), 0);
  const Result r = run("import lammps layer.dump.gz --out layer --no-plot --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("no velocity profiles"), std::string::npos) << r.out;
  const std::string script = "import h5py, numpy as np\n"
                             "f = h5py.File('" + (dir_ / "layer/run.h5").string() + "')\n"
                             "h = f['profiles/h/value'][:]; r = f['profiles/h/r'][:]; t = f['profiles/h/time'][:]\n"
                             "assert np.allclose(t, [0, 0.5 * np.sqrt(0.5e-3 / 9.8)]), t\n"
                             "assert np.allclose(h[:, r < 3.5e-3], 1.5e-3, atol=1e-12), h\n"
                             "assert 'base_force' in f['observables'].attrs['not_measured']\n"
                             "assert 'vibration_power' not in f['observables']\n";
  write("check.py", script);
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' check.py").c_str()), 0);
}

// vibroheap settles, LAMMPS vibrates what it left (lammps_settle = false).
TEST_F(LammpsEngine, AHeapSettledByVibroheapIsVibratedByLammps) {
  REQUIRE_LAMMPS();
  const Result r = run("run " + kReduced + " --set lammps_settle=false --engine lammps --out handed");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("dem_heap: settled after"), std::string::npos) << "vibroheap's engine settles";
  const std::string deck = slurp(dir_ / "handed/lammps/in.vibroheap");
  EXPECT_NE(deck.find("variable phase index vibrate"), std::string::npos);
  EXPECT_NE(datasets("handed/run.h5").find("observables/power_ratio/value 1"), std::string::npos);
}

// A LAMMPS error is shown with LAMMPS's message and the deck line; no lmp names the install.
TEST_F(LammpsEngine, LammpsErrorsAndAMissingLmpAreExplained) {
  write("fake_lmp", "#!/bin/sh\necho 'LAMMPS (29 Sep 2021 - Update 2)'\necho 'ERROR: Lost atoms: original 10 current 9 (src/thermo.cpp:481)'\n"
                    "echo 'Last command: run 931350 upto'\nexit 1\n");
  fs::permissions(dir_ / "fake_lmp", fs::perms::owner_all);
  const Result failed = run_with("VIBROHEAP_LMP=./fake_lmp", "run " + kReduced + " --engine lammps --out failed");
  EXPECT_EQ(failed.code, 4);
  EXPECT_NE(failed.err.find("LAMMPS stopped: ERROR: Lost atoms"), std::string::npos) << failed.err;
  EXPECT_NE(failed.err.find("deck line: run 931350 upto"), std::string::npos) << failed.err;
  EXPECT_FALSE(fs::exists(dir_ / "failed/run.h5"));
  const Result missing = run_with("PATH=/nonexistent", "run " + kReduced + " --engine lammps --out nolmp");
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("apt-get install lammps openmpi-bin"), std::string::npos) << missing.err;
}

TEST_F(LammpsEngine, WhatCannotBeExportedIsRefusedWithItsReason) {
  const Result continuum = run("export lammps '" VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml' --out x");
  EXPECT_EQ(continuum.code, 2);
  EXPECT_NE(continuum.err.find("a continuum_relaxation study runs on vibroheap only"), std::string::npos) << continuum.err;
  const Result engine = run("run '" VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml' --engine lammps --out y");
  EXPECT_EQ(engine.code, 2);
  EXPECT_NE(engine.err.find("--engine lammps"), std::string::npos) << engine.err;
  const Result elastic = run("export lammps " + kStudy + " --set contact.type=hertz_mindlin --set contact.restitution=1.0 --out z");
  EXPECT_EQ(elastic.code, 2);
  EXPECT_NE(elastic.err.find("the contact law 'hertz_mindlin' cannot be exported"), std::string::npos) << elastic.err;
  const Result no_lmp = run_with("VIBROHEAP_LMP=/nonexistent/lmp", "run " + kReduced + " --engine lammps --out v");
  EXPECT_EQ(no_lmp.code, 2);
  EXPECT_NE(no_lmp.err.find("VIBROHEAP_LMP=/nonexistent/lmp is not an executable LAMMPS"), std::string::npos) << no_lmp.err;
  const Result exported = run("export lammps " + kReduced.substr(0, kReduced.find(" --no-plot")) + " --out e");
  ASSERT_EQ(exported.code, 0) << exported.err;
  const std::string deck = slurp(dir_ / "e/lammps/in.vibroheap");
  EXPECT_NE(deck.find("damping velocity"), std::string::npos);
  EXPECT_NE(deck.find("fix            drive base move variable"), std::string::npos);
}

}  // namespace
}  // namespace vibroheap::testing
