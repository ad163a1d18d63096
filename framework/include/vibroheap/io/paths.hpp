#pragma once
// Where vibroheap reads and writes (docs/errors.md, "Security"). Every file it writes lands under
// the output directory the user chose (--out): a name that comes from a study file, a run file or
// a sweep record — a figure's, a CSV's — is checked here before it is joined to that directory,
// and an output directory is held by one vibroheap at a time. Every file it reads to its end is a
// regular file: a FIFO or a device (/dev/zero) could block or never end.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

namespace vibroheap {

// The problem with `name` as the name of a file directly inside an output directory, or "" when
// it is fine: 1–120 bytes of letters, digits and . _ - + = , ~ (no '/', no leading '.', so no
// "..", no absolute path, no hidden file, no control character).
std::string output_name_problem(const std::string& name);

// `dir / name`, or Error kUsage naming `what` (e.g. "ensemble_figures.0.name") when the name is
// not a plain output name.
std::filesystem::path output_path(const std::filesystem::path& dir, const std::string& name, const std::string& what);

// Error kIo naming `what` ("study file", "LAMMPS dump", ...) unless `path` is an existing regular
// file (symbolic links are followed).
void require_regular_file(const std::filesystem::path& path, const std::string& what);

// The whole text of a small file vibroheap keeps beside its results (sweep.json, point.json, a
// LAMMPS deck, a log), or nullopt when there is none; Error kIo when it is not a regular file or
// is larger than `most_bytes` (a planted FIFO or a huge file would block or exhaust the reader).
std::optional<std::string> read_text_file(const std::filesystem::path& path, const std::string& what,
                                          std::size_t most_bytes = std::size_t(256) << 20);

// Error kIo when `path` (a folder vibroheap writes into, below --out: figures, lammps, segments, a
// point's folder) is a symbolic link: a run directory from someone else could point it anywhere.
void require_no_symlink(const std::filesystem::path& path);

// Holds DIR/.lock (flock) while it lives: a second vibroheap writing into the same directory is
// refused at once (Error kUsage) instead of both failing later. A sweep holds each point's lock
// for the process it starts, which then runs with `held_by_parent`.
class DirectoryLock {
 public:
  // `wait`: block until the holder is done instead of refusing (collect waits for a sweep's).
  DirectoryLock(const std::filesystem::path& dir, bool held_by_parent, bool wait = false);
  ~DirectoryLock();
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace vibroheap
