// riverblock — checkpoint files (see checkpoint.hpp for the layout and the guarantees).
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_util.hpp"

namespace rb::io {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_fail_countdown{0};

// ---- hashing ---------------------------------------------------------------------------------

std::uint64_t mix64(std::uint64_t z) {  // splitmix64 finaliser
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
std::uint64_t bits_of(std::int64_t v) { return std::uint64_t(v); }
std::uint64_t bits_of(std::uint8_t v) { return v; }

// Contribution of element i (global index in storage order) of dataset `seed`.
template <class T>
std::uint64_t element_hash(std::uint64_t seed, std::uint64_t i, T v) {
  return mix64(mix64(i + seed) ^ bits_of(v));
}

template <class T>
hid_t h5_type();
template <>
hid_t h5_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t h5_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <>
hid_t h5_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }

// ---- attributes ------------------------------------------------------------------------------

void write_int_attribute(hid_t obj, const std::string& name, std::int64_t v) {
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  h5::Handle a(H5Acreate2(obj, name.c_str(), H5T_NATIVE_INT64, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
               "create attribute " + name);
  h5::check(H5Awrite(a, H5T_NATIVE_INT64, &v), "write attribute " + name);
}
void write_u64_attribute(hid_t obj, const std::string& name, std::uint64_t v) {
  h5::Handle space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate");
  h5::Handle a(H5Acreate2(obj, name.c_str(), H5T_NATIVE_UINT64, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
               "create attribute " + name);
  h5::check(H5Awrite(a, H5T_NATIVE_UINT64, &v), "write attribute " + name);
}

// Readers return false if the attribute is missing or unreadable.
bool read_attribute(hid_t obj, const std::string& name, hid_t type, void* out) {
  if (H5Aexists(obj, name.c_str()) <= 0) return false;
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (a < 0) return false;
  const herr_t rc = H5Aread(a, type, out);
  H5Aclose(a);
  return rc >= 0;
}
bool read_string_attribute(hid_t obj, const std::string& name, std::string& out) {
  if (H5Aexists(obj, name.c_str()) <= 0) return false;
  const hid_t a = H5Aopen(obj, name.c_str(), H5P_DEFAULT);
  if (a < 0) return false;
  const hid_t t = H5Aget_type(a);
  bool ok = t >= 0 && H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) == 0;
  if (ok) {
    const std::size_t n = H5Tget_size(t);
    std::string buf(n, '\0');
    ok = H5Aread(a, t, buf.data()) >= 0;
    if (ok) out = buf.substr(0, buf.find('\0'));
  }
  if (t >= 0) H5Tclose(t);
  H5Aclose(a);
  return ok;
}

std::string header_text(const CheckpointHeader& h, std::int64_t datasets) {
  return fmt::format("{}\n{}\n{}\n{}\n{}\n{}\n{:.17g}\n{}\n{}", h.format_version, h.program_version,
                     h.case_fingerprint, h.case_yaml, h.case_file, h.ranks, h.t, h.step, datasets);
}

// HDF5 prints its error stack to stderr by default; a refused checkpoint must be one line.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &fn_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() {
    if (!keep_quiet_) H5Eset_auto2(H5E_DEFAULT, fn_, data_);
  }
  /// Leave the printing off: after HDF5 met damaged metadata, switching its printer back on
  /// makes it report "infinite loop closing library" at exit (HDF5 1.10), a second error line.
  void keep_quiet() { keep_quiet_ = true; }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t fn_ = nullptr;
  void* data_ = nullptr;
  bool keep_quiet_ = false;
};

std::string bcast_string(MPI_Comm comm, std::string s) {
  int n = int(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, comm);
  s.resize(std::size_t(n));
  if (n > 0) MPI_Bcast(s.data(), n, MPI_CHAR, 0, comm);
  return s;
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the rename itself is atomic
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void inject_checkpoint_commit_failure(int n) { g_fail_countdown = n; }

std::string case_fingerprint(const CaseConfig& cfg) {
  YAML::Node root = YAML::Load(cfg.effective_yaml);
  if (root.IsMap()) {
    root.remove("output");
    if (root["time"].IsMap()) {
      root["time"].remove("end_time");
      root["time"].remove("max_steps");
    }
  }
  YAML::Emitter out;
  out << root;
  return fmt::format("{:016x}", fnv1a(out.c_str()));
}

// =============================================================================================
// Writing (collective, MPI-IO)

class CheckpointFiles::Writer final : public StateWriter {
 public:
  Writer(MPI_Comm comm, std::string temp_path) : comm_(comm), temp_(std::move(temp_path)) {
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
    h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
    h5::check(H5Pset_fapl_mpio(fapl, comm_, MPI_INFO_NULL), "H5Pset_fapl_mpio");
    // Latest format: checksummed metadata (a damaged header is an HDF5 error, not garbage).
    h5::check(H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST), "H5Pset_libver_bounds");
    file_ = H5Fcreate(temp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (file_ < 0) throw Error("HDF5: cannot create the checkpoint " + temp_);
  }
  ~Writer() override { close(); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void close() {
    if (file_ >= 0) H5Fclose(file_);
    file_ = -1;
  }
  hid_t file() const { return file_; }
  std::int64_t datasets() const { return datasets_; }
  const std::string& temp() const { return temp_; }

  void section(const std::string& name) override { section_ = name; }
  void scalar(const std::string& name, double v) override { write_1d<double>(name, 1, 0, rank_ == 0 ? 1 : 0, &v); }
  void integer(const std::string& name, std::int64_t v) override {
    write_1d<std::int64_t>(name, 1, 0, rank_ == 0 ? 1 : 0, &v);
  }
  void text(const std::string& name, const std::string& v) override {
    write_1d<std::uint8_t>(name, v.size(), 0, rank_ == 0 ? v.size() : 0,
                           reinterpret_cast<const std::uint8_t*>(v.data()));
  }
  void array(const std::string& name, std::span<const double> v) override {
    write_1d<double>(name, v.size(), 0, rank_ == 0 ? v.size() : 0, v.data());
  }
  void pieces(const std::string& name, std::span<const double> local) override { write_pieces(name, local); }
  void pieces(const std::string& name, std::span<const std::int64_t> local) override { write_pieces(name, local); }
  void per_rank(const std::string& name, double local) override {
    write_1d<double>(name, std::size_t(size_), std::size_t(rank_), 1, &local);
  }
  void box(const std::string& name, const std::array<long, 3>& global, const std::array<long, 3>& start,
           const std::array<long, 3>& count, std::span<const double> local) override {
    const std::size_t n = std::size_t(count[0] * count[1] * count[2]);
    RB_CHECK(local.size() == n, "checkpoint box " << name << ": " << local.size() << " values for a box of " << n);
    const hsize_t g[3] = {hsize_t(global[2]), hsize_t(global[1]), hsize_t(global[0])};
    const hsize_t s[3] = {hsize_t(start[2]), hsize_t(start[1]), hsize_t(start[0])};
    const hsize_t c[3] = {hsize_t(count[2]), hsize_t(count[1]), hsize_t(count[0])};
    const std::string path = full(name);
    const std::uint64_t seed = fnv1a(path);
    std::uint64_t h = 0;
    std::size_t q = 0;
    for (long k = 0; k < count[2]; ++k)
      for (long j = 0; j < count[1]; ++j)
        for (long i = 0; i < count[0]; ++i, ++q) {
          const std::uint64_t gi =
              (std::uint64_t(start[2] + k) * std::uint64_t(global[1]) + std::uint64_t(start[1] + j)) *
                  std::uint64_t(global[0]) +
              std::uint64_t(start[0] + i);
          h += element_hash(seed, gi, local[q]);
        }
    write_dataset(path, H5T_NATIVE_DOUBLE, 3, g, s, c, local.data(), h);
  }

 private:
  std::string full(const std::string& name) const { return "/" + section_ + "/" + name; }

  template <class T>
  void write_pieces(const std::string& name, std::span<const T> local) {
    long long n = (long long)local.size(), offset = 0, total = 0;
    MPI_Exscan(&n, &offset, 1, MPI_LONG_LONG, MPI_SUM, comm_);
    if (rank_ == 0) offset = 0;
    MPI_Allreduce(&n, &total, 1, MPI_LONG_LONG, MPI_SUM, comm_);
    write_1d<T>(name, std::size_t(total), std::size_t(offset), local.size(), local.data());
  }

  template <class T>
  void write_1d(const std::string& name, std::size_t total, std::size_t offset, std::size_t count, const T* data) {
    const std::string path = full(name);
    const std::uint64_t seed = fnv1a(path);
    std::uint64_t h = 0;
    for (std::size_t i = 0; i < count; ++i) h += element_hash(seed, offset + i, data[i]);
    const hsize_t g[1] = {total}, s[1] = {offset}, c[1] = {count};
    write_dataset(path, h5_type<T>(), 1, g, s, c, data, h);
  }

  void write_dataset(const std::string& path, hid_t type, int rank, const hsize_t* gdims, const hsize_t* start,
                     const hsize_t* count, const void* data, std::uint64_t local_hash) {
    std::uint64_t hash = 0;
    MPI_Allreduce(&local_hash, &hash, 1, MPI_UINT64_T, MPI_SUM, comm_);  // wraps mod 2^64
    const h5::Handle ds = h5::write_collective(file_, path, type, rank, gdims, start, count, data, " in " + temp_);
    write_u64_attribute(ds, "checksum", hash);
    ++datasets_;
  }

  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  std::string temp_, section_ = "driver";
  hid_t file_ = -1;
  std::int64_t datasets_ = 0;
};

CheckpointFiles::CheckpointFiles(MPI_Comm comm, const CaseConfig& cfg, std::string resume_prefix)
    : comm_(comm),
      dir_(cfg.output.dir),
      fingerprint_(case_fingerprint(cfg)),
      case_yaml_(cfg.effective_yaml),
      case_file_(cfg.file),
      resume_prefix_(std::move(resume_prefix)) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
}

CheckpointFiles::~CheckpointFiles() = default;

StateWriter& CheckpointFiles::begin(double t_s, long step) {
  RB_CHECK(!writer_, "a checkpoint is already open");
  t0_ = MPI_Wtime();
  // Every rank must use the same temporary name: rank 0's.
  const std::string tmp = bcast_string(comm_, temp_path_for(path()));
  writer_ = std::make_unique<Writer>(comm_, tmp);
  header_t_ = t_s;
  header_step_ = step;
  return *writer_;
}

void CheckpointFiles::abandon() {
  if (!writer_) return;
  writer_->close();
  MPI_Barrier(comm_);
  if (rank_ == 0) std::remove(writer_->temp().c_str());
  writer_.reset();
}

CheckpointRecord CheckpointFiles::commit() {
  RB_CHECK(writer_, "no checkpoint is open");
  CheckpointHeader h;
  h.format_version = kCheckpointFormatVersion;
  h.program_version = RB_VERSION;
  h.case_fingerprint = fingerprint_;
  h.case_yaml = case_yaml_;
  h.case_file = case_file_;
  h.ranks = size_;
  h.t = header_t_;
  h.step = header_step_;
  const hid_t f = writer_->file();
  write_int_attribute(f, "format_version", h.format_version);
  h5::write_string_attribute(f, "program_version", h.program_version);
  h5::write_string_attribute(f, "case_fingerprint", h.case_fingerprint);
  h5::write_string_attribute(f, "case_yaml", h.case_yaml);
  h5::write_string_attribute(f, "case_file", h.case_file);
  write_int_attribute(f, "ranks", h.ranks);
  h5::write_double_attribute(f, "time_s", h.t);
  write_int_attribute(f, "step", h.step);
  write_int_attribute(f, "datasets", writer_->datasets());
  write_u64_attribute(f, "header_checksum", fnv1a(header_text(h, writer_->datasets())));
  h5::check(H5Fflush(f, H5F_SCOPE_GLOBAL), "flush " + writer_->temp());
  writer_->close();
  MPI_Barrier(comm_);
  std::string err;
  double bytes = 0;
  if (rank_ == 0) {
    try {
      bytes = double(fs::file_size(writer_->temp()));
      if (g_fail_countdown > 0 && --g_fail_countdown == 0)
        throw Error("injected fault: crash before " + writer_->temp() + " replaces " + path());
      // Keep the current checkpoint as checkpoint.prev.h5 (a second name for the same file),
      // then replace checkpoint.h5: at every instant checkpoint.h5 is a whole checkpoint.
      if (fs::exists(path())) {
        const std::string link_tmp = temp_path_for(prev_path());
        std::remove(link_tmp.c_str());
        if (::link(path().c_str(), link_tmp.c_str()) != 0)
          throw Error("cannot link " + path() + " to " + link_tmp + ": " + std::strerror(errno));
        if (std::rename(link_tmp.c_str(), prev_path().c_str()) != 0)
          throw Error("cannot rename " + link_tmp + " to " + prev_path() + ": " + std::strerror(errno));
      }
      commit_file(writer_->temp(), path());
      fsync_dir(dir_);
    } catch (const std::exception& e) {
      err = e.what();
    }
  }
  err = bcast_string(comm_, err);
  MPI_Bcast(&bytes, 1, MPI_DOUBLE, 0, comm_);
  writer_.reset();
  if (!err.empty()) throw Error("checkpoint: " + err);
  double seconds = MPI_Wtime() - t0_;
  MPI_Bcast(&seconds, 1, MPI_DOUBLE, 0, comm_);
  return {path(), bytes, seconds};
}

std::string CheckpointFiles::resume_command(const std::string& checkpoint) const {
  return resume_prefix_ + " " + checkpoint;
}

// =============================================================================================
// Verifying (rank 0, serial HDF5)

namespace {

struct VisitData {
  std::vector<std::string> datasets;
};

herr_t collect_datasets(hid_t g, const char* name, const H5L_info_t*, void* p) {
  H5O_info_t info;
  if (H5Oget_info_by_name(g, name, &info, H5P_DEFAULT) < 0) return -1;
  if (info.type == H5O_TYPE_DATASET) static_cast<VisitData*>(p)->datasets.push_back(std::string("/") + name);
  return 0;
}

template <class T>
std::uint64_t hash_all(hid_t ds, const std::string& path, std::size_t n, std::string& err) {
  std::vector<T> v(n);
  if (n > 0 && H5Dread(ds, h5_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) {
    err = "cannot read " + path + " (damaged)";
    return 0;
  }
  const std::uint64_t seed = fnv1a(path);
  std::uint64_t h = 0;
  for (std::size_t i = 0; i < n; ++i) h += element_hash(seed, i, v[i]);
  return h;
}

std::string verify_dataset(hid_t file, const std::string& path) {
  const hid_t ds = H5Dopen2(file, path.c_str(), H5P_DEFAULT);
  if (ds < 0) return "cannot open " + path + " (damaged)";
  std::string err;
  std::uint64_t stored = 0;
  if (!read_attribute(ds, "checksum", H5T_NATIVE_UINT64, &stored)) err = path + " has no readable checksum";
  const hid_t space = H5Dget_space(ds), type = H5Dget_type(ds);
  const hssize_t n = space >= 0 ? H5Sget_simple_extent_npoints(space) : -1;
  if (err.empty() && (n < 0 || type < 0)) err = "cannot read the shape of " + path + " (damaged)";
  std::uint64_t h = 0;
  if (err.empty()) {
    const H5T_class_t cls = H5Tget_class(type);
    const std::size_t size = H5Tget_size(type);
    if (cls == H5T_FLOAT && size == 8) h = hash_all<double>(ds, path, std::size_t(n), err);
    else if (cls == H5T_INTEGER && size == 8) h = hash_all<std::int64_t>(ds, path, std::size_t(n), err);
    else if (cls == H5T_INTEGER && size == 1) h = hash_all<std::uint8_t>(ds, path, std::size_t(n), err);
    else err = path + " has an unexpected type";
  }
  if (err.empty() && h != stored) err = "checksum mismatch in " + path + " (the file is corrupted)";
  if (type >= 0) H5Tclose(type);
  if (space >= 0) H5Sclose(space);
  H5Dclose(ds);
  return err;
}

}  // namespace

std::string verify_checkpoint(const std::string& path, CheckpointHeader* header_out) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "no such checkpoint file";
  if (fs::file_size(path, ec) == 0) return "the file is empty (truncated)";
  QuietHdf5 quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0)
    return "not an HDF5 file, or truncated or damaged at its start (HDF5 cannot find a superblock)";
  // Strong close: whatever a damaged object header left open is closed with the file.
  h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  if (file < 0) return "HDF5 cannot open it: truncated (shorter than its header says) or damaged";
  std::string err;
  CheckpointHeader h;
  std::int64_t v64 = 0, datasets = 0;
  std::uint64_t header_sum = 0;
  const htri_t has_version = H5Aexists(file, "format_version");
  if (has_version < 0) {
    err = "HDF5 cannot read the root group's metadata (damaged: a checksum of the file's structure fails)";
  } else if (has_version == 0 || !read_attribute(file, "format_version", H5T_NATIVE_INT64, &v64)) {
    err = "not a riverblock checkpoint (no format_version attribute)";
  } else if (v64 != kCheckpointFormatVersion) {
    err = fmt::format("checkpoint format version {}; this riverblock ({}) reads version {}", v64, RB_VERSION,
                      kCheckpointFormatVersion);
  } else {
    h.format_version = int(v64);
    std::int64_t ranks = 0, step = 0;
    const bool ok = read_string_attribute(file, "program_version", h.program_version) &&
                    read_string_attribute(file, "case_fingerprint", h.case_fingerprint) &&
                    read_string_attribute(file, "case_yaml", h.case_yaml) &&
                    read_string_attribute(file, "case_file", h.case_file) &&
                    read_attribute(file, "ranks", H5T_NATIVE_INT64, &ranks) &&
                    read_attribute(file, "time_s", H5T_NATIVE_DOUBLE, &h.t) &&
                    read_attribute(file, "step", H5T_NATIVE_INT64, &step) &&
                    read_attribute(file, "datasets", H5T_NATIVE_INT64, &datasets) &&
                    read_attribute(file, "header_checksum", H5T_NATIVE_UINT64, &header_sum);
    h.ranks = int(ranks);
    h.step = long(step);
    if (!ok) err = "the header attributes are missing or unreadable (damaged)";
    else if (fnv1a(header_text(h, datasets)) != header_sum) err = "header checksum mismatch (the file is corrupted)";
  }
  if (err.empty()) {
    VisitData vd;
    if (H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_datasets, &vd) < 0) {
      err = "cannot list its datasets (damaged)";
    } else if (std::int64_t(vd.datasets.size()) != datasets) {
      err = fmt::format("{} datasets, the header says {} (damaged)", vd.datasets.size(), datasets);
    } else {
      for (const auto& d : vd.datasets) {
        err = verify_dataset(file, d);
        if (!err.empty()) break;
      }
    }
  }
  if (H5Fclose(file) < 0 && err.empty()) err = "HDF5 cannot close it (damaged)";
  if (!err.empty()) quiet.keep_quiet();
  if (err.empty() && header_out) *header_out = h;
  return err;
}

// =============================================================================================
// Reading (every rank, serial HDF5, after rank 0 verified the file)

CheckpointReader::CheckpointReader(MPI_Comm comm, const std::string& path) : comm_(comm), path_(path) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &size_);
  std::string err;
  if (rank_ == 0) err = verify_checkpoint(path, &header_);
  err = bcast_string(comm_, err);
  if (!err.empty()) throw InputError(path, "", "refused as a checkpoint: " + err);
  // The header on every rank.
  std::int64_t ints[3] = {header_.format_version, header_.ranks, header_.step};
  MPI_Bcast(ints, 3, MPI_INT64_T, 0, comm_);
  MPI_Bcast(&header_.t, 1, MPI_DOUBLE, 0, comm_);
  header_.format_version = int(ints[0]), header_.ranks = int(ints[1]), header_.step = long(ints[2]);
  header_.program_version = bcast_string(comm_, header_.program_version);
  header_.case_fingerprint = bcast_string(comm_, header_.case_fingerprint);
  header_.case_yaml = bcast_string(comm_, header_.case_yaml);
  header_.case_file = bcast_string(comm_, header_.case_file);
  QuietHdf5 quiet;
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  int ok = file_ >= 0, all = 0;
  MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, comm_);
  if (!all) throw Error("HDF5: cannot open the verified checkpoint " + path + " on every rank");
}

CheckpointReader::~CheckpointReader() {
  if (file_ >= 0) H5Fclose(hid_t(file_));
}

namespace {

// Open dataset `path` of `file`, or throw the InputError of a checkpoint without it.
h5::Handle open_dataset(long long file, const std::string& ckpt, const std::string& path) {
  QuietHdf5 quiet;
  if (H5Lexists(hid_t(file), path.c_str(), H5P_DEFAULT) <= 0)
    throw InputError(ckpt, path, "not in the checkpoint (written by another version, or another case?)");
  return h5::Handle(H5Dopen2(hid_t(file), path.c_str(), H5P_DEFAULT), H5Dclose, "open " + path + " in " + ckpt);
}

std::vector<hsize_t> dims_of(hid_t ds) {
  h5::Handle space(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const int r = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> d(std::size_t(std::max(r, 0)));
  if (r > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
  return d;
}

hsize_t size_of(const std::vector<hsize_t>& d) {
  hsize_t n = 1;
  for (hsize_t x : d) n *= x;
  return n;
}

// Read count entries from offset of a 1-D dataset (count may be 0).
template <class T>
void read_1d(hid_t ds, const std::string& path, hsize_t offset, hsize_t count, T* out) {
  if (count == 0) return;
  h5::Handle fspace(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const hsize_t s[1] = {offset}, c[1] = {count};
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, s, nullptr, c, nullptr), "select " + path);
  h5::Handle mspace(H5Screate_simple(1, c, nullptr), H5Sclose, "H5Screate_simple");
  h5::check(H5Dread(ds, h5_type<T>(), mspace, fspace, H5P_DEFAULT, out), "read " + path);
}

}  // namespace

bool CheckpointReader::has(const std::string& name) const {
  QuietHdf5 quiet;
  const std::string p = full(name);
  // H5Lexists needs the parent group to exist.
  const std::string group = "/" + section_;
  return H5Lexists(hid_t(file_), group.c_str(), H5P_DEFAULT) > 0 && H5Lexists(hid_t(file_), p.c_str(), H5P_DEFAULT) > 0;
}

double CheckpointReader::scalar(const std::string& name) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  if (size_of(dims_of(ds)) != 1) throw InputError(path_, p, "is not a scalar");
  double v = 0;
  read_1d<double>(ds, p, 0, 1, &v);
  return v;
}

std::int64_t CheckpointReader::integer(const std::string& name) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  if (size_of(dims_of(ds)) != 1) throw InputError(path_, p, "is not a scalar");
  std::int64_t v = 0;
  read_1d<std::int64_t>(ds, p, 0, 1, &v);
  return v;
}

std::string CheckpointReader::text(const std::string& name) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  const hsize_t n = size_of(dims_of(ds));
  std::vector<std::uint8_t> b(n);
  read_1d<std::uint8_t>(ds, p, 0, n, b.data());
  return std::string(b.begin(), b.end());
}

std::vector<double> CheckpointReader::array(const std::string& name) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  const hsize_t n = size_of(dims_of(ds));
  std::vector<double> v(n);
  if (n > 0) h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read " + p);
  return v;
}

template <class T>
void CheckpointReader::read_pieces(const std::string& name, std::span<T> local) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  const hsize_t n_saved = size_of(dims_of(ds));
  long long n = (long long)local.size(), offset = 0, total = 0;
  MPI_Exscan(&n, &offset, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  if (rank_ == 0) offset = 0;
  MPI_Allreduce(&n, &total, 1, MPI_LONG_LONG, MPI_SUM, comm_);
  if (hsize_t(total) != n_saved)
    throw InputError(path_, p, fmt::format("holds {} entries, this run has {} (a different case?)", n_saved, total));
  read_1d<T>(ds, p, hsize_t(offset), hsize_t(n), local.data());
}

void CheckpointReader::pieces(const std::string& name, std::span<double> local) const { read_pieces(name, local); }
void CheckpointReader::pieces(const std::string& name, std::span<std::int64_t> local) const {
  read_pieces(name, local);
}

double CheckpointReader::per_rank_share(const std::string& name) const {
  const std::vector<double> v = array(name);
  if (int(v.size()) != header_.ranks)
    throw InputError(path_, full(name), fmt::format("has {} values for {} ranks", v.size(), header_.ranks));
  if (header_.ranks == size_) return v[std::size_t(rank_)];
  if (rank_ != 0) return 0.0;
  double s = 0;
  for (double x : v) s += x;
  return s;
}

void CheckpointReader::box(const std::string& name, const std::array<long, 3>& global,
                           const std::array<long, 3>& start, const std::array<long, 3>& count,
                           std::span<double> local) const {
  const std::string p = full(name);
  h5::Handle ds = open_dataset(file_, path_, p);
  const std::vector<hsize_t> d = dims_of(ds);
  if (d.size() != 3 || d[0] != hsize_t(global[2]) || d[1] != hsize_t(global[1]) || d[2] != hsize_t(global[0]))
    throw InputError(path_, p,
                     fmt::format("the checkpoint's grid is {} cells, this case has {} x {} x {} (a different case?)",
                                 d.size() == 3 ? fmt::format("{} x {} x {}", d[2], d[1], d[0]) : std::string("not 3-D"),
                                 global[0], global[1], global[2]));
  const std::size_t n = std::size_t(count[0] * count[1] * count[2]);
  RB_CHECK(local.size() == n, "checkpoint box " << p << ": " << local.size() << " values for a box of " << n);
  if (n == 0) return;
  h5::Handle fspace(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const hsize_t s[3] = {hsize_t(start[2]), hsize_t(start[1]), hsize_t(start[0])};
  const hsize_t c[3] = {hsize_t(count[2]), hsize_t(count[1]), hsize_t(count[0])};
  h5::check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, s, nullptr, c, nullptr), "select " + p);
  h5::Handle mspace(H5Screate_simple(3, c, nullptr), H5Sclose, "H5Screate_simple");
  h5::check(H5Dread(ds, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, local.data()), "read " + p);
}

}  // namespace rb::io
