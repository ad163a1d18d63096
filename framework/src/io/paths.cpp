#include "vibroheap/io/paths.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"

namespace vibroheap {

std::string output_name_problem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (name.size() > 120) return "is " + std::to_string(name.size()) + " bytes long; at most 120";
  if (name.front() == '.') return "starts with '.' (a hidden file, or a way out of the output directory)";
  for (const unsigned char c : name) {
    const bool plain = std::isalnum(c) || c == '.' || c == '_' || c == '-' || c == '+' || c == '=' || c == ',' || c == '~';
    if (plain) continue;
    if (c == '/' || c == '\\') return "holds a '" + std::string(1, char(c)) + "': a name, not a path, lands in the output directory";
    char shown[8];
    std::snprintf(shown, sizeof shown, c >= 0x20 && c < 0x7f ? "'%c'" : "\\x%02x", c);
    return std::string("holds ") + shown + "; names use letters, digits and . _ - + = , ~";
  }
  return "";
}

std::filesystem::path output_path(const std::filesystem::path& dir, const std::string& name, const std::string& what) {
  if (const std::string problem = output_name_problem(name); !problem.empty()) {
    std::string shown;
    for (const unsigned char c : name.substr(0, 80)) shown += c >= 0x20 && c < 0x7f ? char(c) : '?';
    throw Error(ErrorCategory::kUsage, what + " = \"" + shown + "\" " + problem + "\n  it names a file in " + dir.string() +
                                           " (--out); e.g. \"c_vs_vvib\"");
  }
  return dir / name;
}

void require_regular_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw Error(ErrorCategory::kIo, "cannot read " + what + " '" + path.string() + "': no such file");
  if (!std::filesystem::is_regular_file(status))
    throw Error(ErrorCategory::kIo, "cannot read " + what + " '" + path.string() +
                                        "': not a regular file (a directory, device or pipe); give the file itself");
}

std::optional<std::string> read_text_file(const std::filesystem::path& path, const std::string& what, std::size_t most_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return std::nullopt;
  require_regular_file(path, what);
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size > most_bytes)
    throw Error(ErrorCategory::kIo, "cannot read " + what + " '" + path.string() + "': " +
                                        (ec ? ec.message() : std::to_string(size) + " bytes, more than such a file holds"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCategory::kIo, "cannot read " + what + " '" + path.string() + "': " + std::strerror(errno));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void require_no_symlink(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_symlink(path, ec))
    throw Error(ErrorCategory::kIo, "'" + path.string() + "' is a symbolic link: vibroheap writes only into folders of its own below "
                                    "--out\n  remove the link (the run directory may come from someone else), then run the command again");
}

DirectoryLock::DirectoryLock(const std::filesystem::path& dir, bool held_by_parent, bool wait) {
  if (held_by_parent) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ErrorCategory::kIo, "cannot create the output directory '" + dir.string() + "': " + ec.message());
  const auto path = dir / ".lock";
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(ErrorCategory::kIo, "cannot create '" + path.string() + "': " + std::strerror(errno));
  int locked;
  while ((locked = flock(fd_, LOCK_EX | (wait ? 0 : LOCK_NB))) != 0 && errno == EINTR && wait && !interrupt_requested()) {
  }
  if (locked != 0 && wait) {
    close(fd_);
    fd_ = -1;
    throw_if_interrupted("waiting for " + path.string());
  }
  if (locked != 0) {
    close(fd_);
    fd_ = -1;
    throw Error(ErrorCategory::kUsage, "another vibroheap is writing into '" + dir.string() + "' (it holds " + path.string() +
                                           ")\n  wait for it to finish, or choose another --out");
  }
}

DirectoryLock::~DirectoryLock() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace vibroheap
