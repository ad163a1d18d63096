#pragma once
// Rows of a long run's measurements, by named channel, between checkpoints. Each checkpoint writes
// the rows measured since the previous one to a segment file and clears them; at the end the run
// file is assembled from the segments in order and what is still in memory, so an interrupted run
// loses no frame and measures none twice (the DEM run driver; docs/dem.md).
#include <cstddef>
#include <map>
#include <span>
#include <string>
#include <vector>

namespace vibroheap {

class OutputFile;
class InputFile;

class FrameStore {
 public:
  struct Channel {
    std::vector<double> data;            // rows, each of row_shape's product values
    std::vector<std::size_t> row_shape;  // {} for a scalar per row
    std::string unit;
    std::size_t rows = 0;
  };

  void define(const std::string& name, std::vector<std::size_t> row_shape, std::string unit);
  void append(const std::string& name, std::span<const double> row);
  void append(const std::string& name, double value) { append(name, std::span<const double>(&value, 1)); }
  bool empty() const;  // no rows in any channel
  // Each channel as /<name> of shape {rows, row_shape...}.
  void write(OutputFile& out) const;
  void clear();
  // Appends the rows of a segment file written by a store with the same channels.
  void append_file(const InputFile& in);
  // Appends all rows of `other` (same channels).
  void append_all(const FrameStore& other);
  const Channel& operator[](const std::string& name) const { return channels_.at(name); }
  FrameStore empty_copy() const;  // the same channels, no rows

 private:
  std::map<std::string, Channel> channels_;
};

}  // namespace vibroheap
