#pragma once
// The one HDF5 writer of vibroheap (docs/architecture.md, "Output"). Only framework/src/io includes hdf5.h.
//
// A run's file is written as `<name>.partial` and renamed to `<name>` by commit() after a flush
// and fsync, so an interrupted run never leaves a file that looks complete; the destructor of an
// uncommitted file removes the partial file. Every dataset carries a `unit` attribute.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace vibroheap {

class OutputFile {
 public:
  // Writes go to `<final_path>.partial`, created with the H5MD 1.1 header (creator = vibroheap +
  // version) at the first write.
  explicit OutputFile(std::filesystem::path final_path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Datasets; parent groups are created as needed. `shape` empty means 1-D of data.size().
  void write(const std::string& path, std::span<const double> data, const std::string& unit,
             std::vector<std::size_t> shape = {});
  void write(const std::string& path, std::span<const std::int64_t> data, const std::string& unit,
             std::vector<std::size_t> shape = {});
  void write_strings(const std::string& path, const std::vector<std::string>& data);

  // An H5MD time series: <group>/{step, time, value}. `value` has shape {time.size(), value_shape...}.
  void write_series(const std::string& group, std::span<const double> time, std::span<const double> value,
                    const std::string& unit, std::vector<std::size_t> value_shape = {});

  // Attributes on a group or dataset (created as a group when absent).
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, std::int64_t value);
  // A number with its unit: the unit goes into the string attribute `<name>.unit`, which the
  // ensemble results table reads (docs/ensembles.md).
  void set_attribute(const std::string& object, const std::string& name, double value, const std::string& unit);

  // A second name for an existing group or dataset (an HDF5 hard link), e.g. /profiles/h for the
  // first of several compared laws.
  void link(const std::string& existing, const std::string& alias);

  // Flush, close, fsync, rename to the final name, fsync the directory.
  void commit();
  const std::filesystem::path& final_path() const { return final_path_; }

 private:
  struct Handle;
  std::int64_t id();  // the open file, created on first use
  std::unique_ptr<Handle> file_;
  std::filesystem::path final_path_, partial_path_;
  bool committed_ = false;
};

// Read side, for tests, `plot` and the analysis pipeline.
class InputFile {
 public:
  explicit InputFile(const std::filesystem::path& path);
  ~InputFile();
  bool exists(const std::string& path) const;
  std::vector<double> read_reals(const std::string& path, std::vector<std::size_t>* shape = nullptr) const;
  std::string string_attribute(const std::string& object, const std::string& name) const;
  // Names in a group (sorted), whether a path is a group, every scalar numeric attribute of an
  // object (integers as doubles), and a dataset of strings.
  std::vector<std::string> members(const std::string& group) const;
  bool is_group(const std::string& path) const;
  std::vector<std::pair<std::string, double>> numeric_attributes(const std::string& object) const;
  std::vector<std::string> read_strings(const std::string& path) const;

 private:
  struct Handle;
  std::unique_ptr<Handle> file_;
  std::filesystem::path path_;
};

// Atomically replaces `path` with `bytes` (temporary file, fsync, rename, fsync of the directory).
void write_file_atomically(const std::filesystem::path& path, const std::string& bytes);

std::string hdf5_version();

}  // namespace vibroheap
