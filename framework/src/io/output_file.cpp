#include "vibroheap/io/output_file.hpp"
#include "vibroheap/io/paths.hpp"

#include <atomic>
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "vibroheap/core/error.hpp"
#include "vibroheap/core/progress.hpp"
#include "vibroheap/core/version.hpp"

namespace vibroheap {

namespace {

[[noreturn]] void io_fail(const std::string& what, const std::filesystem::path& file) {
  // HDF5 keeps no reason; the system's last one (disk full, quota, file too large) is the useful part.
  const int reason = errno;
  throw Error(ErrorCategory::kIo, "HDF5: " + what + " in '" + file.string() + "'" +
                                      (reason ? std::string(" (") + std::strerror(reason) + ")" : std::string()));
}

// Every HDF5 entry point of vibroheap passes here first. HDF5 registers an atexit handler that
// closes files still open; a file whose flush failed (disk full) stays open in a broken state and
// that handler then crashes inside HDF5 (seen: SIGSEGV in H5F__close_cb during exit(5)). vibroheap
// closes every file it opens itself, so the handler is not needed: H5dont_atexit must come before
// any other HDF5 call. Errors are reported by vibroheap, not printed by HDF5.
void ensure_hdf5() {
  static const bool ready = [] {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)ready;
}

// RAII for one HDF5 identifier.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() { close(); }
  // Closing a dataset is where HDF5 writes its data: the result must be checked.
  herr_t close() {
    const herr_t status = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return status;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void fsync_path(const std::filesystem::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

std::pair<std::string, std::string> split_parent(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos || slash == 0) return {"/", path.substr(slash == 0 ? 1 : 0)};
  return {path.substr(0, slash), path.substr(slash + 1)};
}

}  // namespace

struct OutputFile::Handle {
  hid_t id = -1;
};
struct InputFile::Handle {
  hid_t id = -1;
};

namespace {

// Opens `path` as a group, creating it and its parents when absent.
hid_t open_or_create_group(hid_t file, const std::string& path) {
  if (path == "/") return H5Gopen2(file, "/", H5P_DEFAULT);
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0) return H5Oopen(file, path.c_str(), H5P_DEFAULT);
  Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl, 1);
  return H5Gcreate2(file, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT);
}

void put_string_attribute(hid_t object, const std::string& name, const std::string& value) {
  // Variable-length UTF-8: h5py reads it as str, h5dump prints it whole.
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Id attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* text = value.c_str();
  H5Awrite(attr, type, &text);
}

template <class T>
void put_numeric_attribute(hid_t object, const std::string& name, hid_t type, const T* values, hsize_t n) {
  Id space(n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (H5Aexists(object, name.c_str()) > 0) H5Adelete(object, name.c_str());
  Id attr(H5Acreate2(object, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr, type, values);
}

void write_dataset(hid_t file, const std::filesystem::path& where, const std::string& path, hid_t type,
                   const void* data, std::size_t count, std::vector<std::size_t> shape, const std::string& unit) {
  if (shape.empty()) shape = {count};
  std::size_t total = 1;
  std::vector<hsize_t> dims;
  for (auto s : shape) {
    total *= s;
    dims.push_back(s);
  }
  if (total != count) io_fail("dataset '" + path + "' shape does not match its data", where);
  const auto [parent, name] = split_parent(path);
  Id group(open_or_create_group(file, parent), H5Oclose);
  if (!group.ok()) io_fail("cannot create group '" + parent + "'", where);
  Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  // Compress larger datasets; chunk along the first (time) axis.
  if (total >= 4096) {
    std::vector<hsize_t> chunk = dims;
    std::size_t rest = total / std::max<std::size_t>(dims[0], 1);
    chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<std::size_t>(rest, 1)));
    H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(dcpl, 4);
  }
  Id dset(H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) io_fail("cannot create dataset '" + path + "'", where);
  errno = 0;
  if (count > 0 && H5Dwrite(dset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    io_fail("cannot write dataset '" + path + "'", where);
  put_string_attribute(dset, "unit", unit);
  if (dset.close() < 0) io_fail("cannot write dataset '" + path + "'", where);
}

}  // namespace

OutputFile::OutputFile(std::filesystem::path final_path)
    : file_(std::make_unique<Handle>()), final_path_(std::move(final_path)) {
  ensure_hdf5();  // before any H5T_NATIVE_* (each of which starts the library)
  partial_path_ = final_path_;
  partial_path_ += ".partial";
}

// The file is created at the first write, so a run that writes only at its end (the DEM studies,
// which checkpoint instead) leaves no half-written HDF5 file behind when it is killed.
hid_t OutputFile::id() {
  if (file_->id >= 0) return file_->id;
  std::error_code ec;
  if (!final_path_.parent_path().empty()) std::filesystem::create_directories(final_path_.parent_path(), ec);
  if (ec) throw Error(ErrorCategory::kIo, "cannot create directory '" + final_path_.parent_path().string() + "': " + ec.message());
  // A result from an earlier run under the same name would look current; it goes once this
  // file is committed, not before, so an interrupted rerun keeps the old result.
  ensure_hdf5();
  register_partial_file(partial_path_.string());
  file_->id = H5Fcreate(partial_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file_->id < 0)
    throw Error(ErrorCategory::kIo, "cannot create '" + partial_path_.string() + "': " + std::strerror(errno));
  const std::int64_t h5md_version[2] = {1, 1};
  {
    Id h5md(open_or_create_group(file_->id, "/h5md"), H5Oclose);
    put_numeric_attribute(h5md, "version", H5T_NATIVE_INT64, h5md_version, 2);
  }
  set_attribute("/h5md/author", "name", std::string("vibroheap user"));
  set_attribute("/h5md/creator", "name", std::string("vibroheap"));
  set_attribute("/h5md/creator", "version", std::string(kVersion));
  return file_->id;
}

OutputFile::~OutputFile() {
  if (file_ && file_->id >= 0) H5Fclose(file_->id);
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(partial_path_, ec);
  }
  unregister_partial_file(partial_path_.string());
}

void OutputFile::write(const std::string& path, std::span<const double> data, const std::string& unit,
                       std::vector<std::size_t> shape) {
  write_dataset(id(), partial_path_, path, H5T_NATIVE_DOUBLE, data.data(), data.size(), std::move(shape), unit);
}

void OutputFile::write(const std::string& path, std::span<const std::int64_t> data, const std::string& unit,
                       std::vector<std::size_t> shape) {
  write_dataset(id(), partial_path_, path, H5T_NATIVE_INT64, data.data(), data.size(), std::move(shape), unit);
}

void OutputFile::write_strings(const std::string& path, const std::vector<std::string>& data) {
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  std::vector<const char*> ptrs;
  for (const auto& s : data) ptrs.push_back(s.c_str());
  write_dataset(id(), partial_path_, path, type, ptrs.data(), ptrs.size(), {}, "1");
}

void OutputFile::write_series(const std::string& group, std::span<const double> time, std::span<const double> value,
                              const std::string& unit, std::vector<std::size_t> value_shape) {
  std::vector<std::int64_t> step(time.size());
  for (std::size_t i = 0; i < step.size(); ++i) step[i] = static_cast<std::int64_t>(i);
  std::vector<std::size_t> shape{time.size()};
  shape.insert(shape.end(), value_shape.begin(), value_shape.end());
  write(group + "/step", std::span<const std::int64_t>(step), "1");
  write(group + "/time", time, "s");
  write(group + "/value", value, unit, shape);
}

void OutputFile::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  const hid_t file = id();
  const hid_t handle = H5Lexists(file, object.c_str(), H5P_DEFAULT) > 0 || object == "/"
                           ? H5Oopen(file, object.c_str(), H5P_DEFAULT)
                           : open_or_create_group(file, object);
  Id obj(handle, H5Oclose);
  if (!obj.ok()) io_fail("cannot open '" + object + "'", partial_path_);
  put_string_attribute(obj, name, value);
}

void OutputFile::set_attribute(const std::string& object, const std::string& name, double value) {
  Id obj(open_or_create_group(id(), object), H5Oclose);
  put_numeric_attribute(obj, name, H5T_NATIVE_DOUBLE, &value, 1);
}

void OutputFile::set_attribute(const std::string& object, const std::string& name, double value, const std::string& unit) {
  set_attribute(object, name, value);
  set_attribute(object, name + ".unit", unit);
}

void OutputFile::set_attribute(const std::string& object, const std::string& name, std::int64_t value) {
  Id obj(open_or_create_group(id(), object), H5Oclose);
  put_numeric_attribute(obj, name, H5T_NATIVE_INT64, &value, 1);
}

void OutputFile::link(const std::string& existing, const std::string& alias) {
  const auto [parent, name] = split_parent(alias);
  Id group(open_or_create_group(id(), parent), H5Oclose);
  if (H5Lcreate_hard(id(), existing.c_str(), group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
    io_fail("cannot link '" + alias + "' to '" + existing + "'", partial_path_);
}

void OutputFile::commit() {
  if (committed_) return;
  id();  // a run that wrote nothing still leaves a valid file
  errno = 0;
  if (H5Fflush(file_->id, H5F_SCOPE_GLOBAL) < 0 || H5Fclose(file_->id) < 0) {
    file_->id = -1;
    io_fail("cannot flush and close", partial_path_);
  }
  file_->id = -1;
  fsync_path(partial_path_, false);
  std::error_code ec;
  std::filesystem::rename(partial_path_, final_path_, ec);
  if (ec) throw Error(ErrorCategory::kIo, "cannot rename '" + partial_path_.string() + "' to '" + final_path_.string() + "': " + ec.message());
  unregister_partial_file(partial_path_.string());
  fsync_path(final_path_.parent_path().empty() ? "." : final_path_.parent_path(), true);
  committed_ = true;
}

InputFile::InputFile(const std::filesystem::path& path) : file_(std::make_unique<Handle>()), path_(path) {
  ensure_hdf5();
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) require_regular_file(path, "HDF5 file");
  const ReadDeadline deadline(path.string());
  file_->id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_->id < 0) throw Error(ErrorCategory::kIo, "cannot open HDF5 file '" + path.string() + "'");
}

InputFile::~InputFile() {
  if (file_->id >= 0) H5Fclose(file_->id);
}

bool InputFile::exists(const std::string& path) const {
  const ReadDeadline deadline(path_.string());
  // H5Lexists needs every parent to exist; walk down.
  std::size_t pos = 1;
  while (true) {
    pos = path.find('/', pos);
    const std::string prefix = path.substr(0, pos);
    if (H5Lexists(file_->id, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
    ++pos;
  }
}

namespace {
std::string count_text(double n) {
  char text[40];
  std::snprintf(text, sizeof text, "%.0f", n);
  return text;
}
}  // namespace

std::vector<double> InputFile::read_reals(const std::string& path, std::vector<std::size_t>* shape) const {
  const ReadDeadline deadline(path_.string());
  Id dset(H5Dopen2(file_->id, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) io_fail("no dataset '" + path + "'", path_);
  Id space(H5Dget_space(dset), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 0)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  double total_d = 1;
  if (shape) shape->clear();
  for (auto d : dims) {
    total_d *= double(d);
    if (shape) shape->push_back(d);
  }
  // A damaged or hostile header can claim any extent; refuse before allocating it. A claim beyond
  // the memory available now is refused, and so is one that the bytes stored cannot hold: no
  // deflate stream expands more than ~1032:1, so a claim above 1100 × the storage is not data.
  if (!memory_problem(8 * total_d, "").empty())
    io_fail("dataset '" + path + "' claims " + count_text(total_d) + " values, more than the memory available holds (a damaged file?)", path_);
  const double stored = static_cast<double>(H5Dget_storage_size(dset));
  if (8 * total_d > std::max(1100.0 * stored, double(1 << 20)))
    io_fail("dataset '" + path + "' claims " + count_text(total_d) + " values in " + count_text(stored) +
                " stored bytes (a damaged file?)", path_);
  const auto total = static_cast<std::size_t>(total_d);
  std::vector<double> out(total);
  if (total && H5Dread(dset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    io_fail("cannot read '" + path + "'", path_);
  return out;
}

std::string InputFile::string_attribute(const std::string& object, const std::string& name) const {
  const ReadDeadline deadline(path_.string());
  Id obj(H5Oopen(file_->id, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) io_fail("no object '" + object + "'", path_);
  Id attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) io_fail("no attribute '" + name + "' on '" + object + "'", path_);
  Id type(H5Aget_type(attr), H5Tclose);
  if (H5Tis_variable_str(type) > 0) {
    char* s = nullptr;
    H5Aread(attr, type, &s);  // the file's own type: HDF5 will not convert between character sets
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  std::string out(H5Tget_size(type), '\0');
  H5Aread(attr, type, out.data());
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

std::vector<std::string> InputFile::members(const std::string& group) const {
  const ReadDeadline deadline(path_.string());
  Id g(H5Gopen2(file_->id, group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) io_fail("no group '" + group + "'", path_);
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
  };
  H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names);
  return names;
}

bool InputFile::is_group(const std::string& path) const {
  if (!exists(path)) return false;
  const ReadDeadline deadline(path_.string());
  H5O_info_t info;
  return H5Oget_info_by_name(file_->id, path.c_str(), &info, H5P_DEFAULT) >= 0 && info.type == H5O_TYPE_GROUP;
}

std::vector<std::pair<std::string, double>> InputFile::numeric_attributes(const std::string& object) const {
  const ReadDeadline deadline(path_.string());
  Id obj(H5Oopen(file_->id, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) io_fail("no object '" + object + "'", path_);
  std::vector<std::pair<std::string, double>> out;
  auto collect = [](hid_t location, const char* name, const H5A_info_t*, void* data) -> herr_t {
    Id attr(H5Aopen(location, name, H5P_DEFAULT), H5Aclose);
    Id type(H5Aget_type(attr), H5Tclose);
    Id space(H5Aget_space(attr), H5Sclose);
    const H5T_class_t cls = H5Tget_class(type);
    if ((cls == H5T_INTEGER || cls == H5T_FLOAT) && H5Sget_simple_extent_npoints(space) == 1) {
      double v = 0;
      if (H5Aread(attr, H5T_NATIVE_DOUBLE, &v) >= 0) static_cast<std::vector<std::pair<std::string, double>>*>(data)->emplace_back(name, v);
    }
    return 0;
  };
  H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &out);
  return out;
}

std::vector<std::string> InputFile::read_strings(const std::string& path) const {
  const ReadDeadline deadline(path_.string());
  Id dset(H5Dopen2(file_->id, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dset.ok()) io_fail("no dataset '" + path + "'", path_);
  Id space(H5Dget_space(dset), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  Id file_type(H5Dget_type(dset), H5Tclose);
  if (n < 0 || H5Tis_variable_str(file_type) <= 0) io_fail("'" + path + "' is not a dataset of strings", path_);
  if (!memory_problem(64.0 * double(n), "").empty())
    io_fail("dataset '" + path + "' claims " + std::to_string(n) + " strings, more than memory holds (a damaged file?)", path_);
  std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
  if (n && H5Dread(dset, file_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) io_fail("cannot read '" + path + "'", path_);
  std::vector<std::string> out;
  for (char* p : ptrs) out.emplace_back(p ? p : "");
  H5Dvlen_reclaim(file_type, space, H5P_DEFAULT, ptrs.data());
  return out;
}

void write_file_atomically(const std::filesystem::path& path, const std::string& bytes) {
  // A temporary name of this process alone: shards of one sweep started at the same moment, or two
  // threads, never write through each other's file (rename then replaces the target atomically).
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += "." + std::to_string(getpid()) + "." + std::to_string(counter++) + ".tmp";
  register_partial_file(tmp.string());
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) {
      std::filesystem::remove(tmp, ec);
      unregister_partial_file(tmp.string());
      throw Error(ErrorCategory::kIo, "cannot write '" + tmp.string() + "'");
    }
  }
  fsync_path(tmp, false);
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    unregister_partial_file(tmp.string());
    throw Error(ErrorCategory::kIo, "cannot rename '" + tmp.string() + "' to '" + path.string() + "': " + ec.message());
  }
  unregister_partial_file(tmp.string());
  fsync_path(path.parent_path().empty() ? "." : path.parent_path(), true);
}

std::string hdf5_version() {
  ensure_hdf5();
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

}  // namespace vibroheap
