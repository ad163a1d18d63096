// The fuzz harness's runner (tests/fuzz/fuzz.py): runs many `vibroheap` command lines one after the
// other inside this one process, where a fresh `vibroheap` process would spend ~30 ms loading its
// libraries (and a fork ~15 ms copying pages on this VM), so thousands of cases fit in CI.
//
// Each case runs as `vibroheap ARGS` would: its own working directory, stdout and stderr in files
// there, the exit code run_cli returns. A case that kills the process (a signal) or runs past the
// time bound ends the runner: the results written so far say which case it was, and fuzz.py reports
// that case and starts the runner again after it.
//
// usage: fuzz_runner MANIFEST RESULTS FIRST TIMEOUT_SECONDS
//   MANIFEST: one case per line, fields separated by tabs: working directory, then the arguments
//   RESULTS:  appended, one line per case from FIRST on: "INDEX start", then "INDEX exit CODE
//             SECONDS" or "INDEX timeout SECONDS"
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "vibroheap/app/cli.hpp"

namespace {

using Clock = std::chrono::steady_clock;

std::FILE* g_results = nullptr;
std::atomic<long> g_case{-1};
std::atomic<long long> g_started_ns{0};

long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// Ends the process when a case runs past the bound: a hang is a finding, and nothing can stop a
// loop that does not look for a signal except leaving it.
void watchdog(double timeout) {
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const long k = g_case.load();
    if (k >= 0 && (now_ns() - g_started_ns.load()) * 1e-9 > timeout) {
      std::fprintf(g_results, "%ld timeout %.3f\n", k, timeout);
      std::fflush(g_results);
      ::_exit(0);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: fuzz_runner MANIFEST RESULTS FIRST TIMEOUT_SECONDS\n");
    return 2;
  }
  std::vector<std::pair<std::string, std::vector<std::string>>> cases;
  std::ifstream manifest(argv[1]);
  // One case a line, fields by tab; a newline or backslash inside a field comes as \n or \\ (fuzz.py
  // puts both into paths and strings on purpose).
  auto unescape = [](const std::string& field) {
    std::string out;
    for (std::size_t i = 0; i < field.size(); ++i) {
      if (field[i] == '\\' && i + 1 < field.size()) {
        out += field[i + 1] == 'n' ? '\n' : field[i + 1];
        ++i;
      } else {
        out += field[i];
      }
    }
    return out;
  };
  for (std::string line; std::getline(manifest, line);) {
    std::istringstream fields(line);
    std::string cwd;
    std::getline(fields, cwd, '\t');
    std::vector<std::string> args;
    for (std::string a; std::getline(fields, a, '\t');) args.push_back(unescape(a));
    cases.emplace_back(unescape(cwd), std::move(args));
  }
  g_results = std::fopen(argv[2], "a");
  if (!g_results) return 2;
  std::thread(watchdog, std::atof(argv[4])).detach();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  for (auto k = static_cast<std::size_t>(std::atol(argv[3])); k < cases.size(); ++k) {
    const auto& [cwd, args] = cases[k];
    std::fprintf(g_results, "%zu start\n", k);
    std::fflush(g_results);
    if (::chdir(cwd.c_str()) != 0) return 2;
    const int out = ::open("stdout.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open("stderr.txt", O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::close(out);
    ::close(err);
    std::vector<std::string> words{"vibroheap"};
    words.insert(words.end(), args.begin(), args.end());
    std::vector<char*> argv_case;
    for (auto& w : words) argv_case.push_back(w.data());
    argv_case.push_back(nullptr);
    g_started_ns = now_ns();
    g_case = static_cast<long>(k);
    const int code = vibroheap::run_cli(static_cast<int>(words.size()), argv_case.data());
    g_case = -1;
    const double seconds = (now_ns() - g_started_ns.load()) * 1e-9;
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out, 1);
    ::dup2(saved_err, 2);
    std::fprintf(g_results, "%zu exit %d %.3f\n", k, code, seconds);
    std::fflush(g_results);
  }
  return 0;
}
