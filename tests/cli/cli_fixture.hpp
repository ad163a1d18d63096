#pragma once
// The CLI test fixture: runs the `vibroheap` binary in a fresh directory and captures its output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace vibroheap::testing {

namespace fs = std::filesystem;

// The reduced 2D heap (R = 8 mm, ~200 grains, 0.1 s of vibration after a 0.05 s ramp): about a
// second on one thread (ctest runs two tests at once, and OpenMP threads on busy cores wait for
// each other), the run the DEM command-line tests share. Its NDT fit keeps μ fixed above
// every slope: three points after 0.1 s often do not curve enough to determine μ (the free fit refuses
// them, exit 4), and these tests are about the run, not the fit.
inline const std::string kReducedDemHeap2d =
    "'" VIBROHEAP_SOURCE_DIR "/studies/dem_heap_2d/study.toml' --set radius=8 --set settle_time=40 --set vibration_time=0.1 "
    "--set excitation.ramp_time=0.05 --set snapshot_interval=0.02 --set positions=[2.0,4.0,6.0] "
    "--set analysis.slope_window=3.0 --set threads=1 --set fits.0.fix_friction=true --set fits.0.friction=1.0";

struct Result {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vibroheap_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  // Runs `vibroheap ARGS` inside the test directory, so paths in messages are short and stable.
  Result run(const std::string& args) { return run_in_shell("", args); }
  Result run_in_shell(const std::string& prefix, const std::string& args) {
    const std::string cmd = "cd '" + dir_.string() + "' && " + prefix + "'" VIBROHEAP_BINARY "' " + args + " >stdout.txt 2>stderr.txt";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "stdout.txt");
    r.err = slurp(dir_ / "stderr.txt");
    return r;
  }
  // `vibroheap ARGS` with environment assignments in front (VAR=value ...).
  Result run_with(const std::string& environment, const std::string& args) { return run_in_shell(environment + " ", args); }
  void write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  // A failed run must leave no run file, complete or partial.
  void expect_no_output(const std::string& out = "out") {
    EXPECT_FALSE(fs::exists(dir_ / out / "run.h5"));
    EXPECT_FALSE(fs::exists(dir_ / out / "run.h5.partial"));
  }

  fs::path dir_;
};

}  // namespace vibroheap::testing
