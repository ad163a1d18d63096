#include "vibroheap/io/frame_store.hpp"

#include "vibroheap/io/output_file.hpp"

namespace vibroheap {

void FrameStore::define(const std::string& name, std::vector<std::size_t> row_shape, std::string unit) {
  channels_[name] = Channel{{}, std::move(row_shape), std::move(unit), 0};
}

void FrameStore::append(const std::string& name, std::span<const double> row) {
  Channel& c = channels_.at(name);
  c.data.insert(c.data.end(), row.begin(), row.end());
  ++c.rows;
}

bool FrameStore::empty() const {
  for (const auto& [name, c] : channels_)
    if (c.rows) return false;
  return true;
}

void FrameStore::write(OutputFile& out) const {
  for (const auto& [name, c] : channels_) {
    std::vector<std::size_t> shape{c.rows};
    shape.insert(shape.end(), c.row_shape.begin(), c.row_shape.end());
    out.write("/" + name, std::span<const double>(c.data), c.unit, shape);
  }
}

void FrameStore::clear() {
  for (auto& [name, c] : channels_) {
    c.data.clear();
    c.rows = 0;
  }
}

void FrameStore::append_file(const InputFile& in) {
  for (auto& [name, c] : channels_) {
    std::vector<std::size_t> shape;
    const std::vector<double> rows = in.read_reals("/" + name, &shape);
    c.data.insert(c.data.end(), rows.begin(), rows.end());
    c.rows += shape.empty() ? 0 : shape[0];
  }
}

void FrameStore::append_all(const FrameStore& other) {
  for (const auto& [name, c] : other.channels_) {
    Channel& target = channels_.at(name);
    target.data.insert(target.data.end(), c.data.begin(), c.data.end());
    target.rows += c.rows;
  }
}

FrameStore FrameStore::empty_copy() const {
  FrameStore s = *this;
  s.clear();
  return s;
}

}  // namespace vibroheap
