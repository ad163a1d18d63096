#include "vibroheap/ensemble/runner.hpp"
#include "vibroheap/io/paths.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "vibroheap/core/cpu.hpp"
#include "vibroheap/core/fingerprint.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/io/output_file.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {

namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

std::filesystem::path own_executable() {
  std::error_code ec;
  std::string exe = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  if (ec) throw Error(ErrorCategory::kRuntime, "cannot find the vibroheap executable (/proc/self/exe): " + ec.message());
  // A rebuild while the sweep runs replaces the file: the link then ends in " (deleted)". The
  // points still run this sweep's binary (spawn execs /proc/self/exe); the path is for point.json.
  const std::string deleted = " (deleted)";
  if (exe.size() > deleted.size() && exe.compare(exe.size() - deleted.size(), deleted.size(), deleted) == 0)
    exe.resize(exe.size() - deleted.size());
  return exe;
}

json manifest(const StudyFile& base, const EnsembleSpec& spec, const SweepOptions& options) {
  json m{{"format", "vibroheap sweep 1"},
         {"study", options.study_path},
         {"study_text", base.text},
         {"overrides", options.overrides},
         {"sweeps", options.sweeps},
         {"engine", options.engine.name},
         {"points", json::array()}};
  const std::size_t count = sweep_point_count(spec);
  for (std::size_t i = 0; i < count; ++i) {
    const SweepPoint p = sweep_point(spec, i);
    json values = json::object();
    for (const auto& [key, value] : p.values) values[key] = toml_text(value);
    m["points"].push_back({{"index", p.index}, {"name", p.name}, {"values", values}});
  }
  return m;
}

// What a sweep directory's record says differently from this sweep, one line each.
std::vector<std::string> manifest_differences(const json& had, const json& wanted) {
  std::vector<std::string> differ;
  auto text = [](const json& j) { return j.is_string() ? j.get<std::string>() : j.dump(); };
  if (had.value("study_text", json()) != wanted["study_text"]) differ.push_back("the study file's text");
  if (had.value("overrides", json::array()) != wanted["overrides"])
    differ.push_back("--set: " + text(had.value("overrides", json::array())) + " then, " + text(wanted["overrides"]) + " now");
  if (had.value("engine", json("vibroheap")) != wanted["engine"])
    differ.push_back("the engine: " + text(had.value("engine", json("vibroheap"))) + " then, " + text(wanted["engine"]) + " now");
  if (had.value("points", json::array()) != wanted["points"])
    differ.push_back("the points (" + std::to_string(had.value("points", json::array()).size()) + " then, " +
                     std::to_string(wanted["points"].size()) + " now, or other values)");
  return differ;
}

// A sweep directory belongs to one sweep: the same study text, --set, engine and points, or
// --overwrite (which then reruns every point whose results were made with other parameters).
// Shards starting at the same moment take turns here (DIR/.sweep.lock).
void claim_directory(const SweepOptions& options, const json& wanted) {
  const auto path = options.out_dir / "sweep.json";
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir / "points", ec);
  if (ec) throw Error(ErrorCategory::kIo, "cannot create '" + (options.out_dir / "points").string() + "': " + ec.message());
  const int lock = open((options.out_dir / ".sweep.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock < 0) throw Error(ErrorCategory::kIo, "cannot create " + (options.out_dir / ".sweep.lock").string() + ": " + std::strerror(errno));
  while (flock(lock, LOCK_EX) != 0 && errno == EINTR) {
  }
  struct Unlock {
    int fd;
    ~Unlock() { close(fd); }
  } unlock{lock};
  if (std::filesystem::exists(path, ec)) {
    json had;
    try {
      had = json::parse(read_text_file(path, "sweep record").value_or(""));
      if (!had.is_object()) throw json::type_error::create(302, "not an object", nullptr);
    } catch (const json::exception&) {
      if (!options.overwrite)
        throw Error(ErrorCategory::kIo, path.string() + " is damaged; pass --overwrite to start the sweep in " +
                                            options.out_dir.string() + " afresh");
    }
    if (had == wanted) return;
    const auto differences = had.is_object() ? manifest_differences(had, wanted) : std::vector<std::string>{};
    if (!options.overwrite && !differences.empty()) {  // the study's path alone may differ: the same sweep
      std::string lines;
      for (const auto& d : differences) lines += "\n    " + d;
      throw Error(ErrorCategory::kUsage, "'" + options.out_dir.string() + "' holds a different sweep (" + path.string() +
                                             " differs in:" + lines + ")\n  its points' results belong to that sweep: choose another "
                                             "--out, or pass --overwrite to rerun the points whose parameters changed");
    }
  }
  write_file_atomically(path, wanted.dump(2) + "\n");
}

}  // namespace

bool run_has_failed_fit(const std::filesystem::path& run_file) {
  try {
    return !InputFile(run_file).string_attribute("/fits", "failed").empty();
  } catch (const Error&) {
    return false;  // no /fits, or no failure recorded
  }
}

std::string point_fingerprint(const std::string& config_json, const std::string& engine) {
  return fingerprint(config_json + "\nengine=" + (engine.empty() ? "vibroheap" : engine));
}

namespace {

// The engine that made a run file: "lammps" or "vibroheap" (a file without /engine).
std::string run_engine(const InputFile& in) {
  try {
    return in.string_attribute("/engine", "name").rfind("lammps", 0) == 0 ? "lammps" : "vibroheap";
  } catch (const Error&) {
    return "vibroheap";
  }
}

void flatten(const json& j, const std::string& path, std::map<std::string, std::string>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten(v, path.empty() ? k : path + "." + k, out);
  } else if (j.is_array() && !j.empty() && (j.front().is_object())) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], path + "." + std::to_string(i), out);
  } else {
    out[path] = j.dump();
  }
}

}  // namespace

std::string parameter_differences(const std::string& expected_json, const std::string& found_json) {
  std::map<std::string, std::string> want, got;
  try {
    flatten(json::parse(expected_json), "", want);
    flatten(json::parse(found_json), "", got);
  } catch (const json::exception&) {
    return "its recorded parameters cannot be read";
  }
  std::vector<std::string> lines;
  for (const auto& [key, value] : want) {
    const auto it = got.find(key);
    if (it == got.end()) lines.push_back(key + " = " + value + " here, absent there");
    else if (it->second != value) lines.push_back(key + " = " + value + " here, " + it->second + " there");
  }
  for (const auto& [key, value] : got)
    if (!want.count(key)) lines.push_back(key + " = " + value + " there, absent here");
  if (lines.empty()) return "";
  const std::size_t shown = std::min<std::size_t>(lines.size(), 4);
  std::string text;
  for (std::size_t i = 0; i < shown; ++i) text += (i ? "; " : "") + lines[i];
  if (lines.size() > shown) text += "; and " + std::to_string(lines.size() - shown) + " more";
  return text;
}

std::string run_file_fingerprint(const std::filesystem::path& run_file, std::string* config_json) {
  const InputFile in(run_file);
  const std::string config = in.string_attribute("/parameters", "config");
  if (config_json) *config_json = config;
  return point_fingerprint(config, run_engine(in));
}

namespace {

// The parameters a checkpoint will resume with (its recorded study text and overrides), resolved
// as `vibroheap resume` resolves them.
std::string checkpoint_fingerprint(const std::filesystem::path& checkpoint, const Registry& registry, std::string* config_json) {
  const InputFile in(checkpoint);
  StudyFile file = parse_study_text(in.string_attribute("/study/texts", "study_text"), in.string_attribute("/study/texts", "study_path"));
  take_ensemble(file, {});
  std::istringstream lines(in.string_attribute("/study/texts", "overrides"));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) apply_override(file, line);
  const std::string config = resolve_study(file, registry).to_json();
  if (config_json) *config_json = config;
  std::string engine = "vibroheap";
  try {
    engine = in.string_attribute("/study/texts", "engine");
  } catch (const Error&) {
  }
  return point_fingerprint(config, engine);
}

enum class PointState { kDone, kResume, kRun, kStale };

// What a point's directory holds, against the fingerprint of the parameters the sweep gives it: a
// finished run of those parameters (done), an unfinished checkpoint of them (resume), nothing
// usable (run), or results made with other parameters (stale: never reused).
PointState point_state(const std::filesystem::path& dir, const std::string& expected, const Registry& registry) {
  std::error_code ec;
  if (std::filesystem::exists(dir / "run.h5", ec)) {
    try {
      if (run_file_fingerprint(dir / "run.h5") != expected) return PointState::kStale;
    } catch (const Error&) {
      return PointState::kStale;  // unreadable, or without a record of its parameters
    }
    // A run whose fit failed keeps its measurements in run.h5 but is not finished: run it again.
    return run_has_failed_fit(dir / "run.h5") ? PointState::kRun : PointState::kDone;
  }
  if (std::filesystem::exists(dir / "checkpoint.h5", ec)) {
    try {
      if (InputFile(dir / "checkpoint.h5").string_attribute("/study/texts", "phase") == "done") return PointState::kRun;
      return checkpoint_fingerprint(dir / "checkpoint.h5", registry, nullptr) == expected ? PointState::kResume : PointState::kStale;
    } catch (const std::exception&) {
      return PointState::kStale;  // damaged, or of a study this vibroheap cannot read
    }
  }
  return PointState::kRun;
}

// Why a stale point is stale, for the message that refuses to reuse it.
std::string stale_reason(const std::filesystem::path& dir, const std::string& expected_json, const Registry& registry) {
  std::string found;
  std::error_code ec;
  try {
    if (std::filesystem::exists(dir / "run.h5", ec)) run_file_fingerprint(dir / "run.h5", &found);
    else checkpoint_fingerprint(dir / "checkpoint.h5", registry, &found);
  } catch (const std::exception&) {
    return "its run file or checkpoint cannot be read as a run of this study";
  }
  const std::string differ = parameter_differences(expected_json, found);
  return differ.empty() ? "it was made with another engine" : differ;
}

// --overwrite of a stale point: what its directory held goes, the point runs afresh.
void clear_point(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const char* name : {"run.h5", "checkpoint.h5", "point.json", "run.xdmf"}) std::filesystem::remove(dir / name, ec);
  for (const char* name : {"segments", "lammps", "figures"}) std::filesystem::remove_all(dir / name, ec);
}

struct Running {
  pid_t pid;
  std::size_t point;
  Clock::time_point started;
  std::vector<std::string> command;
};

pid_t spawn(const std::vector<std::string>& command, const std::filesystem::path& log, const std::filesystem::path& executable) {
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(ErrorCategory::kRuntime, std::string("cannot start a sweep point: fork: ") + std::strerror(errno));
  if (pid == 0) {
    // A point dies with its sweep (kill -9 of the sweep included): SIGTERM makes a DEM point
    // write its checkpoint, so rerunning the sweep resumes it.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(143);
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW, 0644);  // never through a planted link
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> argv;
    for (const auto& a : command) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // The running image, even if its file was replaced since (a rebuild during the sweep): every
    // point runs the same code as the sweep that started it. From Python, the CLI named.
    execv(executable.empty() ? "/proc/self/exe" : executable.c_str(), argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  return pid;
}

std::string last_error_line(const std::filesystem::path& log) {
  std::istringstream in(read_text_file(log, "point log").value_or(""));
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("error", 0) == 0) last = line;
  return last;
}

std::string duration(double s) {
  char text[32];
  if (s < 90) std::snprintf(text, sizeof text, "%.0f s", s);
  else if (s < 5400) std::snprintf(text, sizeof text, "%.0f min", s / 60);
  else std::snprintf(text, sizeof text, "%.1f h", s / 3600);
  return text;
}

}  // namespace

int run_sweep(const StudyFile& base, const EnsembleSpec& spec, const SweepOptions& options, const Registry& registry) {
  if (options.shards == 0 || options.shard >= options.shards)
    throw Error(ErrorCategory::kUsage, "--shard " + std::to_string(options.shard) + "/" + std::to_string(options.shards) +
                                           ": expected I/N with 0 <= I < N");
  // This shard's points, validated one at a time before any runs, each with the fingerprint of
  // its resolved parameters and engine (what its results must have been made with to be reused).
  std::vector<std::size_t> mine;
  std::vector<std::string> expected;
  const std::string engine = options.engine.name.empty() ? "vibroheap" : options.engine.name;
  validate_points(base, spec, registry, [&](std::size_t i) { return i % options.shards == options.shard; },
                  [&](const SweepPoint& p, const ParameterSet& config) {
                    mine.push_back(p.index);
                    expected.push_back(point_fingerprint(config.to_json(), engine));
                  });
  claim_directory(options, manifest(base, spec, options));
  auto fingerprint_of = [&](std::size_t index) {
    return expected[static_cast<std::size_t>(std::lower_bound(mine.begin(), mine.end(), index) - mine.begin())];
  };
  auto point_dir = [&](const SweepPoint& p) { return options.out_dir / "points" / p.name; };

  const std::string exe = options.executable.empty() ? own_executable().string() : options.executable.string();
  std::vector<std::size_t> waiting;
  std::size_t done = 0, failed = 0, skipped = 0;
  std::vector<std::string> stale;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const SweepPoint p = sweep_point(spec, mine[k]);
    const auto dir = point_dir(p);
    const PointState state = point_state(dir, expected[k], registry);
    if (state == PointState::kStale) {
      if (options.overwrite) {
        clear_point(dir);
      } else {
        if (stale.size() < 4)
          stale.push_back(p.name + ": " + stale_reason(dir, resolve_study(point_study(base, p), registry).to_json(), registry));
        else stale.push_back("");
        continue;
      }
    }
    if (state == PointState::kDone) ++skipped, ++done;
    else waiting.push_back(p.index);
  }
  if (!stale.empty()) {
    std::string lines;
    for (const auto& line : stale)
      if (!line.empty()) lines += "\n    " + line;
    if (stale.size() > 4) lines += "\n    and " + std::to_string(stale.size() - 4) + " more";
    throw Error(ErrorCategory::kUsage, std::to_string(stale.size()) + " point(s) in " + (options.out_dir / "points").string() +
                                           " hold results made with other parameters than this sweep gives them (here: the sweep; "
                                           "there: the point's files):" + lines +
                                           "\n  they are not reused: pass --overwrite to run them again, or choose another --out");
  }
  // By default as many points at once as there are cores, each with the cores left to it: points
  // side by side scale perfectly, threads of one point do not (docs/ensembles.md: two seeds of
  // dem_heap_2d at once take 0.7 of the time of running them one after the other on two threads).
  const int cores = usable_cores();
  const int jobs = options.jobs > 0 ? options.jobs : std::clamp(static_cast<int>(waiting.size()), 1, cores);
  const int threads = options.threads > 0 ? options.threads : std::max(1, cores / jobs);
  const std::size_t selected = waiting.size() + skipped;
  if (!options.quiet)
    std::fprintf(stderr, "sweep: %zu points%s, %zu finished earlier; %d at a time, %d thread%s each\n", selected,
                 options.shards > 1 ? (" (shard " + std::to_string(options.shard) + "/" + std::to_string(options.shards) + " of " +
                                       std::to_string(sweep_point_count(spec)) + ")").c_str() : "",
                 skipped, jobs, threads, threads == 1 ? "" : "s");

  std::vector<Running> running;
  std::vector<std::string> failures;
  double finished_wall = 0;
  std::size_t finished_here = 0;
  const auto started = Clock::now();
  auto last_line = Clock::now() - std::chrono::hours(1);
  const bool tty = isatty(2);
  auto report = [&](bool force) {
    if (options.quiet) return;
    const auto now = Clock::now();
    if (!force && now - last_line < std::chrono::seconds(tty ? 1 : 30)) return;
    last_line = now;
    std::string eta;
    if (finished_here > 0) {
      const double mean = finished_wall / double(finished_here);
      eta = ", ETA " + duration(mean * (double(waiting.size()) + 0.5 * double(running.size())) / double(jobs));
    }
    std::fprintf(stderr, "%ssweep: %zu/%zu done%s, %zu running, %zu waiting, %s%s%s", tty ? "\r" : "", done, selected,
                 failed ? (" (" + std::to_string(failed) + " failed)").c_str() : "", running.size(), waiting.size(),
                 duration(std::chrono::duration<double>(now - started).count()).c_str(), eta.c_str(), tty ? "   " : "\n");
    std::fflush(stderr);
  };

  bool stopping = false, changed = true, told_busy = false;
  while (!waiting.empty() || !running.empty()) {
    if (interrupt_requested() && !stopping) {
      stopping = true;  // each point checkpoints (DEM) or removes its partial file, then the sweep stops
      for (const Running& r : running) kill(r.pid, interrupt_category() == ErrorCategory::kInterrupted ? SIGINT : SIGTERM);
    }
    // A point runs only while its process holds DIR/points/<name>/.lock (inherited across exec):
    // a point left running by a killed sweep finishes its checkpoint before the new sweep decides
    // how to continue it, and two sweeps (or a requeued batch task) never run one point twice.
    std::vector<std::size_t> busy;
    while (!stopping && !waiting.empty() && int(running.size()) < jobs) {
      const SweepPoint p = sweep_point(spec, waiting.front());
      waiting.erase(waiting.begin());
      const auto dir = point_dir(p);
      require_no_symlink(dir);
      std::filesystem::create_directories(dir);
      const int lock = open((dir / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
      if (lock < 0) throw Error(ErrorCategory::kIo, "cannot create " + (dir / ".lock").string() + ": " + std::strerror(errno));
      if (flock(lock, LOCK_EX | LOCK_NB) != 0) {
        close(lock);
        busy.push_back(p.index);
        if (!told_busy && !options.quiet)
          std::fprintf(stderr, "sweep: point %s is still running in another process; waiting for it\n", p.name.c_str());
        told_busy = true;
        continue;
      }
      // Decided now that no other process works there.
      PointState state = point_state(dir, fingerprint_of(p.index), registry);
      if (state == PointState::kDone) {  // that other process finished it
        close(lock);
        ++done;
        changed = true;
        continue;
      }
      if (state == PointState::kStale) {  // written by another process since this sweep looked
        if (!options.overwrite) {
          close(lock);
          ++failed;
          failures.push_back(p.name + ": now holds results made with other parameters (written by another process meanwhile); "
                             "rerun with --overwrite to replace them");
          changed = true;
          continue;
        }
        clear_point(dir);
        state = PointState::kRun;
      }
      std::vector<std::string> command{exe};
      if (state == PointState::kResume) {
        command.insert(command.end(), {"resume", dir.string(), "--point"});
      } else {
        // The study as this sweep read it (sweep.json), not the file as it may have been edited since.
        command.insert(command.end(), {"run", options.study_path, "--point", "--recorded-study", (options.out_dir / "sweep.json").string(),
                                       "--out", dir.string()});
        for (const auto& o : options.overrides) command.insert(command.end(), {"--set", o});
        for (const auto& a : p.assignments()) command.insert(command.end(), {"--set", a});
      }
      if (engine == "lammps") {  // every point runs on the sweep's engine, as its command line said
        if (state != PointState::kResume) command.insert(command.end(), {"--engine", "lammps"});
        command.insert(command.end(), {"--np", std::to_string(options.engine.ranks)});
        if (!options.engine.launcher.empty()) command.insert(command.end(), {"--launcher", options.engine.launcher});
      }
      command.insert(command.end(), {"--threads", std::to_string(threads), "--quiet"});
      if (!options.plot) command.push_back("--no-plot");
      running.push_back({spawn(command, dir / "log.txt", options.executable), p.index, Clock::now(), command});
      close(lock);  // the child holds the lock from here
    }
    waiting.insert(waiting.end(), busy.begin(), busy.end());
    if (stopping) waiting.clear();
    report(changed);
    changed = false;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      if (running.empty() && waiting.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      report(false);
      continue;
    }
    auto it = std::find_if(running.begin(), running.end(), [&](const Running& r) { return r.pid == pid; });
    if (it == running.end()) continue;
    const SweepPoint p = sweep_point(spec, it->point);
    const auto dir = point_dir(p);
    const double wall = std::chrono::duration<double>(Clock::now() - it->started).count();
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const bool ok = rc == 0 && point_state(dir, fingerprint_of(p.index), registry) == PointState::kDone;
    const std::string state = ok ? "done" : (rc == 130 || rc == 143) ? "interrupted" : "failed";
    json record{{"name", p.name}, {"status", state}, {"exit_code", rc}, {"wall_time", wall}, {"command", it->command},
                {"fingerprint", fingerprint_of(p.index)}};
    write_file_atomically(dir / "point.json", record.dump(2) + "\n");
    if (ok) {
      ++done;
      ++finished_here;
      finished_wall += wall;
    } else if (state == "failed") {
      ++failed;
      const std::string why = last_error_line(dir / "log.txt");
      failures.push_back(p.name + ": exit " + std::to_string(rc) + (why.empty() ? "" : " (" + why + ")") + "; log: " +
                         (dir / "log.txt").string());
    }
    running.erase(it);
    changed = true;
  }
  if (!options.quiet && tty) std::fputc('\n', stderr);
  throw_if_interrupted("the sweep (finished points are kept; run the same command to continue)");
  if (!options.quiet && finished_here > 0)
    std::fprintf(stderr, "sweep: %zu points ran in %.2f s, %d at a time; their own wall times add up to %.2f s\n", finished_here,
                 std::chrono::duration<double>(Clock::now() - started).count(), jobs, finished_wall);
  for (const auto& f : failures) std::fprintf(stderr, "error: sweep point %s\n", f.c_str());

  if (options.shards == 1) {
    try {
      for (const auto& f : collect_ensemble(options.out_dir, registry, options.quiet, options.plot)) std::printf("wrote %s\n", f.c_str());
    } catch (const Error& e) {
      if (!failed) throw;
      std::fprintf(stderr, "error: collect: %s\n", e.what());  // the failed points are the error the sweep exits with
    }
  } else if (!options.quiet) {
    std::fprintf(stderr, "sweep: shard %zu/%zu finished; once every shard has: vibroheap collect %s\n", options.shard,
                 options.shards, options.out_dir.c_str());
  }
  if (failed)
    throw Error(ErrorCategory::kRuntime, std::to_string(failed) + " of " + std::to_string(selected) +
                                             " sweep points failed (above); the results table marks them, and rerunning the "
                                             "command runs only the points that did not finish");
  return 0;
}

}  // namespace vibroheap
