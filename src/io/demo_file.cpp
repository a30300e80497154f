#include "axisbench/io/demo_file.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstring>
#include <system_error>

#include "axisbench/core/error.hpp"

namespace axisbench::io {
namespace {

constexpr int kActionSize = 7;

// HDF5 prints its error stack to stderr by default; axisbench reports failures itself.
void SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// An HDF5 identifier closed by the matching H5?close when it goes out of scope.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { Reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 succeeded (a file close flushes).
  bool Close() {
    const bool ok = id_ < 0 || close_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  void Reset() {
    if (id_ >= 0) close_(id_);
    id_ = -1;
  }
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// Throws Error("<file>: <what>") unless `id` is a valid identifier (or status >= 0).
hid_t Check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) throw Error(file + ": HDF5 failed to " + what);
  return id;
}

Handle Group(hid_t parent, const std::string& name, const std::string& file) {
  return {Check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file,
                "create group " + name),
          H5Gclose};
}

// The type h5py uses for numpy bool.
Handle BoolType() {
  Handle t(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const int8_t f = 0, tr = 1;
  H5Tenum_insert(t.get(), "FALSE", &f);
  H5Tenum_insert(t.get(), "TRUE", &tr);
  return t;
}

Handle Utf8StringType() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

void WriteScalarAttribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type,
                          const void* value, const std::string& where) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr;
  if (H5Aexists(obj, name) > 0) {
    attr = Handle(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  } else {
    attr =
        Handle(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  }
  Check(attr.get(), where, std::string("create attribute ") + name);
  Check(H5Awrite(attr.get(), mem_type, value), where, std::string("write attribute ") + name);
}

void WriteDataset(hid_t group, const std::string& name, hid_t file_type, hid_t mem_type,
                  const std::vector<hsize_t>& dims, const void* data, bool frame_chunks,
                  int gzip_level, const std::string& where, bool shuffle = false) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (frame_chunks) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    if (shuffle) H5Pset_shuffle(dcpl.get());  // byte planes of floats compress far better
    H5Pset_deflate(dcpl.get(), static_cast<unsigned>(gzip_level));
  }
  Handle ds(Check(H5Dcreate2(group, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                             H5P_DEFAULT),
                  where, "create dataset " + name),
            H5Dclose);
  Check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), where,
        "write dataset " + name);
}

void CheckName(const std::string& name, const std::string& where) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
    throw InputError(where + ": bad obs name '" + name + "' (non-empty, no '/')");
  }
}

void CheckSize(size_t have, size_t want, const std::string& where) {
  if (have != want) {
    throw InputError(where + ": " + std::to_string(have) + " values, expected " +
                     std::to_string(want));
  }
}

}  // namespace

int ImageSequence::frames() const {
  const size_t frame = static_cast<size_t>(height) * width * 3;
  return frame == 0 ? 0 : static_cast<int>(rgb.size() / frame);
}

int Float32Sequence::frames() const {
  size_t frame = 1;
  for (int d : frame_shape) frame *= static_cast<size_t>(d);
  return frame == 0 ? 0 : static_cast<int>(values.size() / frame);
}

int ArraySequence::frames() const {
  size_t frame = 1;
  for (int d : frame_shape) frame *= static_cast<size_t>(d);
  return frame == 0 ? 0 : static_cast<int>(values.size() / frame);
}

// ------------------------------------------------------------------------------- writer

struct DemoWriter::Impl {
  std::filesystem::path path;
  std::filesystem::path partial;
  Options options;
  Handle file;
  Handle data;
  int demos = 0;
  int64_t total = 0;
  bool closed = false;

  std::string Where() const { return partial.string(); }

  void Flush() { Check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), Where(), "flush"); }
};

DemoWriter::DemoWriter(std::filesystem::path path, const std::string& env_args_json)
    : DemoWriter(std::move(path), env_args_json, Options{}) {}

DemoWriter::DemoWriter(std::filesystem::path path, const std::string& env_args_json,
                       Options options)
    : impl_(std::make_unique<Impl>()) {
  SilenceHdf5();
  Impl& m = *impl_;
  m.path = std::move(path);
  m.partial = m.path.string() + ".partial";
  m.options = options;
  if (options.gzip_level < 0 || options.gzip_level > 9) {
    throw InputError("DemoWriter: gzip_level " + std::to_string(options.gzip_level) +
                     " out of range [0, 9]");
  }
  m.file = Handle(H5Fcreate(m.partial.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!m.file.valid()) throw Error(m.Where() + ": cannot create the HDF5 file");
  m.data = Group(m.file.get(), "data", m.Where());
  Handle str = Utf8StringType();
  const char* text = env_args_json.c_str();
  WriteScalarAttribute(m.data.get(), "env_args", str.get(), str.get(), &text, m.Where());
  WriteScalarAttribute(m.data.get(), "total", H5T_STD_I64LE, H5T_NATIVE_INT64, &m.total, m.Where());
  m.Flush();
}

DemoWriter::~DemoWriter() = default;  // Handles close the file; the .partial stays
DemoWriter::DemoWriter(DemoWriter&&) noexcept = default;
DemoWriter& DemoWriter::operator=(DemoWriter&&) noexcept = default;

int DemoWriter::AddDemo(const DemoRecord& d) {
  Impl& m = *impl_;
  if (m.closed) throw Error(m.path.string() + ": AddDemo after Close");
  const int k = m.demos;
  const std::string name = "demo_" + std::to_string(k);
  const std::string where = m.Where() + ": data/" + name;
  const int T = d.num_samples();
  const auto t = static_cast<hsize_t>(T);
  if (T < 1 || d.actions.size() % kActionSize != 0) {
    throw InputError(where + "/actions: " + std::to_string(d.actions.size()) +
                     " values, expected 7 per step and at least one step");
  }
  if (d.state_size < 1) throw InputError(where + "/states: state_size must be positive");
  CheckSize(d.states.size(), t * d.state_size, where + "/states");
  CheckSize(d.rewards.size(), t, where + "/rewards");
  CheckSize(d.dones.size(), t, where + "/dones");
  for (const auto& [key, img] : d.images) {
    CheckName(key, where + "/obs");
    if (img.height < 1 || img.width < 1) {
      throw InputError(where + "/obs/" + key + ": image size must be positive");
    }
    CheckSize(img.rgb.size(), t * img.height * img.width * 3, where + "/obs/" + key);
  }
  auto check_array = [&](const std::string& key, const std::vector<int>& frame_shape,
                         size_t values, bool taken) {
    CheckName(key, where + "/obs");
    if (taken) throw InputError(where + "/obs/" + key + ": given twice");
    size_t frame = 1;
    for (int s : frame_shape) {
      if (s < 1) throw InputError(where + "/obs/" + key + ": frame shape must be positive");
      frame *= static_cast<size_t>(s);
    }
    CheckSize(values, t * frame, where + "/obs/" + key);
  };
  for (const auto& [key, arr] : d.arrays) {
    check_array(key, arr.frame_shape, arr.values.size(), d.images.count(key) != 0);
  }
  for (const auto& [key, arr] : d.float32_arrays) {
    check_array(key, arr.frame_shape, arr.values.size(),
                d.images.count(key) != 0 || d.arrays.count(key) != 0);
  }
  for (const auto& [key, value] : d.attributes) {
    if (key.empty() || key == "num_samples" || key == "seed" || key == "success") {
      throw InputError(where + ": attribute name '" + key + "' is empty or reserved");
    }
  }

  Handle demo = Group(m.data.get(), name, m.Where());
  WriteDataset(demo.get(), "actions", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {t, kActionSize},
               d.actions.data(), false, 0, where);
  WriteDataset(demo.get(), "states", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
               {t, static_cast<hsize_t>(d.state_size)}, d.states.data(), false, 0, where);
  WriteDataset(demo.get(), "rewards", H5T_STD_U8LE, H5T_NATIVE_UINT8, {t}, d.rewards.data(), false,
               0, where);
  WriteDataset(demo.get(), "dones", H5T_STD_U8LE, H5T_NATIVE_UINT8, {t}, d.dones.data(), false, 0,
               where);
  Handle obs = Group(demo.get(), "obs", m.Where());
  for (const auto& [key, img] : d.images) {
    WriteDataset(obs.get(), key, H5T_STD_U8LE, H5T_NATIVE_UINT8,
                 {t, static_cast<hsize_t>(img.height), static_cast<hsize_t>(img.width), 3},
                 img.rgb.data(), true, m.options.gzip_level, where + "/obs");
  }
  for (const auto& [key, arr] : d.arrays) {
    std::vector<hsize_t> dims = {t};
    for (int s : arr.frame_shape) dims.push_back(static_cast<hsize_t>(s));
    WriteDataset(obs.get(), key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, arr.values.data(), false,
                 0, where + "/obs");
  }
  for (const auto& [key, arr] : d.float32_arrays) {
    std::vector<hsize_t> dims = {t};
    for (int s : arr.frame_shape) dims.push_back(static_cast<hsize_t>(s));
    WriteDataset(obs.get(), key, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, dims, arr.values.data(), true,
                 m.options.gzip_level, where + "/obs", true);
  }
  for (const auto& [key, value] : d.attributes) {
    WriteScalarAttribute(demo.get(), key.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, where);
  }
  Handle boolean = BoolType();
  const int8_t success = d.success ? 1 : 0;
  WriteScalarAttribute(demo.get(), "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64, &d.seed, where);
  WriteScalarAttribute(demo.get(), "success", boolean.get(), boolean.get(), &success, where);
  // Last: its presence marks the demo complete.
  const int64_t n = T;
  WriteScalarAttribute(demo.get(), "num_samples", H5T_STD_I64LE, H5T_NATIVE_INT64, &n, where);
  m.total += T;
  WriteScalarAttribute(m.data.get(), "total", H5T_STD_I64LE, H5T_NATIVE_INT64, &m.total, m.Where());
  ++m.demos;
  obs.Close();
  demo.Close();
  m.Flush();
  return k;
}

void DemoWriter::SetDataAttribute(const std::string& name, const std::string& value) {
  Impl& m = *impl_;
  if (m.closed) throw Error(m.path.string() + ": SetDataAttribute after Close");
  if (name.empty() || name == "env_args" || name == "total") {
    throw InputError(m.Where() + ": data attribute name '" + name + "' is empty or reserved");
  }
  Handle str = Utf8StringType();
  const char* text = value.c_str();
  WriteScalarAttribute(m.data.get(), name.c_str(), str.get(), str.get(), &text, m.Where());
  m.Flush();
}

void DemoWriter::Close() {
  Impl& m = *impl_;
  if (m.closed) throw Error(m.path.string() + ": Close called twice");
  m.closed = true;
  m.data.Close();
  if (!m.file.Close()) throw Error(m.Where() + ": HDF5 failed to close the file");
  std::error_code ec;
  std::filesystem::rename(m.partial, m.path, ec);
  if (ec) {
    throw Error(m.Where() + ": cannot rename to " + m.path.string() + ": " + ec.message());
  }
}

int DemoWriter::num_demos() const { return impl_->demos; }
int64_t DemoWriter::total_samples() const { return impl_->total; }
const std::filesystem::path& DemoWriter::path() const { return impl_->path; }
std::filesystem::path DemoWriter::partial_path() const { return impl_->partial; }

// ------------------------------------------------------------------------------- reader

namespace {

struct Dataset {
  Handle ds;
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  size_t type_size = 0;
  bool is_unsigned = false;
};

Dataset OpenDataset(hid_t parent, const std::string& name, const std::string& where) {
  if (H5Lexists(parent, name.c_str(), H5P_DEFAULT) <= 0) {
    throw InputError(where + "/" + name + ": missing");
  }
  Dataset d;
  d.ds = Handle(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ds.valid()) throw InputError(where + "/" + name + ": not a readable dataset");
  Handle space(H5Dget_space(d.ds.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  d.dims.resize(std::max(rank, 0));
  H5Sget_simple_extent_dims(space.get(), d.dims.data(), nullptr);
  Handle type(H5Dget_type(d.ds.get()), H5Tclose);
  d.type_class = H5Tget_class(type.get());
  d.type_size = H5Tget_size(type.get());
  d.is_unsigned = d.type_class == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_NONE;
  return d;
}

std::string Shape(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

template <typename T>
std::vector<T> ReadAll(const Dataset& d, hid_t mem_type, const std::string& where) {
  size_t n = 1;
  for (hsize_t x : d.dims) n *= x;
  std::vector<T> out(n);
  if (n > 0 && H5Dread(d.ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw InputError(where + ": cannot read");
  }
  return out;
}

// Reads a numeric dataset whose first dimension must be `t` and, if `cols` >= 0, whose
// shape must be (t, cols) (or (t,) for cols == 0).
template <typename T>
std::vector<T> ReadTable(hid_t group, const std::string& name, hid_t mem_type, hsize_t t, int cols,
                         const std::string& where, int* actual_cols = nullptr) {
  const Dataset d = OpenDataset(group, name, where);
  const bool ok =
      !d.dims.empty() && d.dims[0] == t &&
      (cols < 0 || (cols == 0 ? d.dims.size() == 1
                              : d.dims.size() == 2 && d.dims[1] == static_cast<hsize_t>(cols)));
  if (!ok || d.type_class == H5T_STRING || d.type_class == H5T_COMPOUND) {
    throw InputError(where + "/" + name + ": shape " + Shape(d.dims) + " does not match " +
                     std::to_string(t) + " samples");
  }
  if (actual_cols != nullptr) *actual_cols = d.dims.size() > 1 ? static_cast<int>(d.dims[1]) : 0;
  return ReadAll<T>(d, mem_type, where + "/" + name);
}

std::string ReadStringAttribute(hid_t obj, const char* name, const std::string& where) {
  if (H5Aexists(obj, name) <= 0) throw InputError(where + ": attribute " + name + " missing");
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) {
    throw InputError(where + ": attribute " + name + " is not a string");
  }
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem = Utf8StringType();
    char* text = nullptr;
    if (H5Aread(attr.get(), mem.get(), &text) < 0) {
      throw InputError(where + ": cannot read attribute " + name);
    }
    std::string out = text != nullptr ? text : "";
    H5free_memory(text);
    return out;
  }
  const size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  if (H5Aread(attr.get(), type.get(), out.data()) < 0) {
    throw InputError(where + ": cannot read attribute " + name);
  }
  out.resize(std::strlen(out.c_str()));
  return out;
}

// Integer (or h5py bool) attribute as int64; nullopt-like via `present`.
bool ReadIntAttribute(hid_t obj, const char* name, int64_t* value, const std::string& where) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  const H5T_class_t c = H5Tget_class(type.get());
  if (c == H5T_ENUM) {
    int8_t v = 0;  // h5py bool
    Handle boolean = BoolType();
    if (H5Aread(attr.get(), boolean.get(), &v) < 0) {
      throw InputError(where + ": cannot read attribute " + name);
    }
    *value = v;
    return true;
  }
  if (c != H5T_INTEGER) throw InputError(where + ": attribute " + name + " is not an integer");
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, value) < 0) {
    throw InputError(where + ": cannot read attribute " + name);
  }
  return true;
}

bool ReadU64Attribute(hid_t obj, const char* name, uint64_t* value, const std::string& where) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle attr(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  if (H5Aread(attr.get(), H5T_NATIVE_UINT64, value) < 0) {
    throw InputError(where + ": cannot read attribute " + name);
  }
  return true;
}

// Every scalar float attribute of `obj` (num_samples, seed and success are integers).
std::map<std::string, double> ReadFloatAttributes(hid_t obj, const std::string& where) {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
    static_cast<std::vector<std::string>*>(out)->push_back(name);
    return 0;
  };
  hsize_t idx = 0;
  if (H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, &idx, collect, &names) < 0) {
    throw InputError(where + ": cannot list attributes");
  }
  std::map<std::string, double> out;
  for (const auto& name : names) {
    Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) throw InputError(where + ": cannot open attribute " + name);
    Handle type(H5Aget_type(attr.get()), H5Tclose);
    Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (H5Tget_class(type.get()) != H5T_FLOAT ||
        H5Sget_simple_extent_npoints(space.get()) != 1) {
      continue;
    }
    double v = 0.0;
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0) {
      throw InputError(where + ": cannot read attribute " + name);
    }
    out[name] = v;
  }
  return out;
}

}  // namespace

struct DemoReader::Impl {
  std::filesystem::path path;
  Handle file;
  Handle data;
  std::string env_args;
  int64_t total = 0;
  int demos = 0;

  std::string Where(int k) const { return path.string() + ": data/demo_" + std::to_string(k); }

  Handle OpenDemo(int k) const {
    if (k < 0 || k >= demos) {
      throw InputError(path.string() + ": demo " + std::to_string(k) + " out of range (" +
                       std::to_string(demos) + " demos)");
    }
    const std::string name = "demo_" + std::to_string(k);
    Handle g(H5Gopen2(data.get(), name.c_str(), H5P_DEFAULT), H5Gclose);
    if (!g.valid()) throw InputError(Where(k) + ": cannot open the group");
    return g;
  }
};

DemoReader::DemoReader(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  SilenceHdf5();
  Impl& m = *impl_;
  m.path = path;
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": file not found");
  m.file = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!m.file.valid()) throw InputError(path.string() + ": not a readable HDF5 file");
  if (H5Lexists(m.file.get(), "data", H5P_DEFAULT) <= 0) {
    throw InputError(path.string() + ": data: missing group");
  }
  m.data = Handle(H5Gopen2(m.file.get(), "data", H5P_DEFAULT), H5Gclose);
  if (!m.data.valid()) throw InputError(path.string() + ": data: not a group");
  m.env_args = ReadStringAttribute(m.data.get(), "env_args", path.string() + ": data");
  if (!ReadIntAttribute(m.data.get(), "total", &m.total, path.string() + ": data")) {
    throw InputError(path.string() + ": data: attribute total missing");
  }
  // demo_0, demo_1, ... must be contiguous (robomimic iterates them by index).
  while (H5Lexists(m.data.get(), ("demo_" + std::to_string(m.demos)).c_str(), H5P_DEFAULT) > 0) {
    ++m.demos;
  }
}

DemoReader::~DemoReader() = default;
DemoReader::DemoReader(DemoReader&&) noexcept = default;
DemoReader& DemoReader::operator=(DemoReader&&) noexcept = default;

const std::filesystem::path& DemoReader::path() const { return impl_->path; }
const std::string& DemoReader::env_args() const { return impl_->env_args; }
int64_t DemoReader::total() const { return impl_->total; }
int DemoReader::num_demos() const { return impl_->demos; }

std::optional<std::string> DemoReader::DataAttribute(const std::string& name) const {
  if (H5Aexists(impl_->data.get(), name.c_str()) <= 0) return std::nullopt;
  return ReadStringAttribute(impl_->data.get(), name.c_str(), impl_->path.string() + ": data");
}

DemoReader::DemoInfo DemoReader::Info(int k) const {
  const Handle g = impl_->OpenDemo(k);
  const std::string where = impl_->Where(k);
  DemoInfo info;
  info.name = "demo_" + std::to_string(k);
  int64_t n = 0;
  if (!ReadIntAttribute(g.get(), "num_samples", &n, where)) {
    throw InputError(where +
                     ": incomplete (no num_samples attribute: its writing was "
                     "interrupted)");
  }
  info.num_samples = static_cast<int>(n);
  ReadU64Attribute(g.get(), "seed", &info.seed, where);
  int64_t success = 0;
  ReadIntAttribute(g.get(), "success", &success, where);
  info.success = success != 0;
  return info;
}

DemoRecord DemoReader::Read(int k, bool with_obs) const {
  const DemoInfo info = Info(k);
  const Handle g = impl_->OpenDemo(k);
  const std::string where = impl_->Where(k);
  const auto t = static_cast<hsize_t>(info.num_samples);
  DemoRecord d;
  d.seed = info.seed;
  d.success = info.success;
  d.actions = ReadTable<float>(g.get(), "actions", H5T_NATIVE_FLOAT, t, kActionSize, where);
  d.states = ReadTable<double>(g.get(), "states", H5T_NATIVE_DOUBLE, t, -1, where, &d.state_size);
  d.rewards = ReadTable<uint8_t>(g.get(), "rewards", H5T_NATIVE_UINT8, t, 0, where);
  d.dones = ReadTable<uint8_t>(g.get(), "dones", H5T_NATIVE_UINT8, t, 0, where);
  d.attributes = ReadFloatAttributes(g.get(), where);
  if (!with_obs) return d;
  if (H5Lexists(g.get(), "obs", H5P_DEFAULT) <= 0) throw InputError(where + "/obs: missing");
  Handle obs(H5Gopen2(g.get(), "obs", H5P_DEFAULT), H5Gclose);
  H5G_info_t ginfo;
  H5Gget_info(obs.get(), &ginfo);
  for (hsize_t i = 0; i < ginfo.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(obs.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    std::string key(static_cast<size_t>(std::max<ssize_t>(len, 0)), '\0');
    H5Lget_name_by_idx(obs.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, key.data(), key.size() + 1,
                       H5P_DEFAULT);
    const std::string at = where + "/obs/" + key;
    const Dataset ds = OpenDataset(obs.get(), key, where + "/obs");
    if (ds.dims.empty() || ds.dims[0] != t) {
      throw InputError(at + ": shape " + Shape(ds.dims) + " does not match " + std::to_string(t) +
                       " samples");
    }
    const bool image = ds.type_class == H5T_INTEGER && ds.type_size == 1 && ds.is_unsigned &&
                       ds.dims.size() == 4 && ds.dims[3] == 3;
    if (image) {
      ImageSequence& img = d.images[key];
      img.height = static_cast<int>(ds.dims[1]);
      img.width = static_cast<int>(ds.dims[2]);
      img.rgb = ReadAll<uint8_t>(ds, H5T_NATIVE_UINT8, at);
    } else if (ds.type_class == H5T_FLOAT && ds.type_size == 4) {
      Float32Sequence& arr = d.float32_arrays[key];
      for (size_t j = 1; j < ds.dims.size(); ++j)
        arr.frame_shape.push_back(static_cast<int>(ds.dims[j]));
      arr.values = ReadAll<float>(ds, H5T_NATIVE_FLOAT, at);
    } else if (ds.type_class == H5T_INTEGER || ds.type_class == H5T_FLOAT) {
      ArraySequence& arr = d.arrays[key];
      for (size_t j = 1; j < ds.dims.size(); ++j)
        arr.frame_shape.push_back(static_cast<int>(ds.dims[j]));
      arr.values = ReadAll<double>(ds, H5T_NATIVE_DOUBLE, at);
    } else {
      throw InputError(at + ": not a numeric dataset");
    }
  }
  return d;
}

}  // namespace axisbench::io
