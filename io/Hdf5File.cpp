#include "io/Hdf5File.hpp"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <numeric>
#include <utility>

namespace femxdem::io {
namespace {

// HDF5 prints its own error stack by default; we report through exceptions instead. Its
// exit handler is turned off: after a write that failed (a full disk) it would close the
// broken file again at exit and crash there; every file is closed by its Hdf5File, and an
// uncommitted one is only a .part that the destructor removes.
struct SilenceHdf5 {
  SilenceHdf5() {
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
};
const SilenceHdf5 silenceOnce;

// RAII for any hid_t with its matching close function.
class Handle {
public:
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

std::uint64_t product(const std::vector<std::uint64_t>& dims) {
  return std::accumulate(dims.begin(), dims.end(), std::uint64_t{1},
                         [](std::uint64_t a, std::uint64_t b) { return a * b; });
}

} // namespace

Hdf5File::Hdf5File(std::string path, std::string openedPath, std::int64_t id, Mode mode)
    : path_(std::move(path)), openedPath_(std::move(openedPath)), id_(id), mode_(mode) {}

Hdf5File::Hdf5File(Hdf5File&& other) noexcept
    : path_(std::move(other.path_)), openedPath_(std::move(other.openedPath_)), id_(other.id_),
      mode_(other.mode_) {
  other.id_ = -1;
}

Hdf5File& Hdf5File::operator=(Hdf5File&& other) noexcept {
  if (this != &other) {
    close();
    path_ = std::move(other.path_);
    openedPath_ = std::move(other.openedPath_);
    id_ = other.id_;
    mode_ = other.mode_;
    other.id_ = -1;
  }
  return *this;
}

Hdf5File::~Hdf5File() {
  const bool uncommitted = id_ >= 0 && mode_ == Mode::Write;
  close();
  if (uncommitted) std::remove(openedPath_.c_str());
}

void Hdf5File::close() noexcept {
  if (id_ >= 0) {
    H5Fclose(static_cast<hid_t>(id_));
    id_ = -1;
  }
}

Hdf5File Hdf5File::create(const std::string& path) {
  const std::string part = path + ".part";
  hid_t id = H5Fcreate(part.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0) {
    std::remove(part.c_str()); // H5Fcreate may leave the empty file of a create that failed
    throw Hdf5Error("cannot create HDF5 file '" + part +
                    "': check that the folder exists, is writable and has space left");
  }
  return Hdf5File(path, part, id, Mode::Write);
}

Hdf5File Hdf5File::openRead(const std::string& path) {
  if (!std::filesystem::exists(path)) throw Hdf5Error("HDF5 file '" + path + "' does not exist");
  if (H5Fis_hdf5(path.c_str()) <= 0) throw Hdf5Error("'" + path + "' is not an HDF5 file");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) throw Hdf5Error("cannot open HDF5 file '" + path + "' for reading");
  return Hdf5File(path, path, id, Mode::Read);
}

Hdf5File Hdf5File::openAppend(const std::string& path) {
  const std::string part = path + ".part";
  if (!std::filesystem::exists(part)) throw Hdf5Error("HDF5 file '" + part + "' does not exist");
  if (H5Fis_hdf5(part.c_str()) <= 0)
    throw Hdf5Error("'" + part + "' is not an HDF5 file to go on writing");
  hid_t id = H5Fopen(part.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) throw Hdf5Error("cannot open HDF5 file '" + part + "' for writing");
  return Hdf5File(path, part, id, Mode::Write);
}

void Hdf5File::flush() {
  if (mode_ != Mode::Write || id_ < 0) fail("flush on a file not open for writing", "/");
  if (H5Fflush(static_cast<hid_t>(id_), H5F_SCOPE_GLOBAL) < 0) failWrite();
}

void Hdf5File::failWrite() const {
  throw Hdf5Error(
      "writing HDF5 file '" + path_ + "' failed (a full disk?): " + path_ +
      (std::filesystem::exists(path_) ? " keeps its earlier contents" : " was not written"));
}

void Hdf5File::fail(const std::string& what, const std::string& object) const {
  throw Hdf5Error("HDF5 file '" + path_ + "': " + what + " '" + object + "'");
}

void Hdf5File::commit() {
  if (mode_ != Mode::Write) fail("commit on a file opened for reading", "/");
  if (id_ < 0) fail("commit on a closed file", "/");
  if (H5Fflush(static_cast<hid_t>(id_), H5F_SCOPE_GLOBAL) < 0) failWrite();
  const bool closed = H5Fclose(static_cast<hid_t>(id_)) >= 0;
  id_ = -1;
  if (!closed) {
    std::remove(openedPath_.c_str());
    failWrite();
  }
  std::error_code ec;
  std::filesystem::rename(openedPath_, path_, ec);
  if (ec)
    throw Hdf5Error("cannot rename '" + openedPath_ + "' to '" + path_ + "': " + ec.message());
}

bool Hdf5File::exists(const std::string& name) const {
  if (name == "/") return true;
  // H5Lexists needs every parent to exist: walk the path.
  std::string partial;
  std::size_t pos = 0;
  while (pos < name.size()) {
    std::size_t next = name.find('/', pos + 1);
    partial = name.substr(0, next);
    if (partial.empty() || partial == "/") {
      pos = next;
      continue;
    }
    if (H5Lexists(static_cast<hid_t>(id_), partial.c_str(), H5P_DEFAULT) <= 0) return false;
    if (next == std::string::npos) break;
    pos = next;
  }
  return true;
}

void Hdf5File::createGroup(const std::string& name) {
  ensureParents(name + "/x");
}

void Hdf5File::ensureParents(const std::string& name) {
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    const std::string group = name.substr(0, pos);
    if (group.empty() || exists(group)) continue;
    Handle g(
        H5Gcreate2(static_cast<hid_t>(id_), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
        H5Gclose);
    if (!g.ok()) fail("cannot create group", group);
  }
}

namespace {
template <class T> struct H5Type;
template <> struct H5Type<double> {
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
  static H5T_class_t cls() { return H5T_FLOAT; }
};
template <> struct H5Type<std::int32_t> {
  static hid_t mem() { return H5T_NATIVE_INT32; }
  static hid_t file() { return H5T_STD_I32LE; }
  static H5T_class_t cls() { return H5T_INTEGER; }
};
template <> struct H5Type<std::uint8_t> {
  static hid_t mem() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
  static H5T_class_t cls() { return H5T_INTEGER; }
};

} // namespace

template <class T>
void Hdf5File::writeTyped(const std::string& name, const std::vector<T>& data,
                          const std::vector<std::uint64_t>& dims) {
  if (mode_ != Mode::Write) fail("write to a file opened for reading", name);
  if (product(dims) != data.size()) fail("dataset size does not match its dimensions for", name);
  ensureParents(name);
  std::vector<hsize_t> hdims(dims.begin(), dims.end());
  Handle space(H5Screate_simple(static_cast<int>(hdims.size()), hdims.data(), nullptr), H5Sclose);
  if (!space.ok()) fail("cannot create dataspace for", name);
  Handle set(H5Dcreate2(static_cast<hid_t>(id_), name.c_str(), H5Type<T>::file(), space.get(),
                        H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  if (!set.ok()) fail("cannot create dataset (does it exist already?)", name);
  if (!data.empty() &&
      H5Dwrite(set.get(), H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0)
    fail("cannot write dataset", name);
}

template <class T>
std::vector<T> Hdf5File::readTyped(const std::string& name,
                                   std::vector<std::uint64_t>* dims) const {
  if (!exists(name)) fail("missing dataset", name);
  Handle set(H5Dopen2(static_cast<hid_t>(id_), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) fail("cannot open dataset", name);
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5Type<T>::cls()) fail("unexpected element type in", name);
  Handle space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("cannot read the shape of", name);
  std::vector<hsize_t> hdims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), hdims.data(), nullptr);
  std::vector<std::uint64_t> d(hdims.begin(), hdims.end());
  // A damaged file can claim any size: refuse more than its own storage could hold
  // (compact and contiguous data take their full size; chunked data can be smaller only
  // through compression, which these files do not use).
  const std::uint64_t bytes = product(d) * H5Tget_size(type.get());
  const hsize_t stored = H5Dget_storage_size(set.get());
  if (product(d) > (std::uint64_t{1} << 36) || (bytes > 0 && stored < bytes && stored > 0))
    fail("the stored size does not match the shape of", name);
  std::vector<T> out(product(d));
  if (!out.empty() &&
      H5Dread(set.get(), H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail("cannot read dataset", name);
  if (dims) *dims = d;
  return out;
}

void Hdf5File::write(const std::string& name, const std::vector<double>& data,
                     const std::vector<std::uint64_t>& dims) {
  writeTyped(name, data, dims);
}
void Hdf5File::write(const std::string& name, const std::vector<std::int32_t>& data,
                     const std::vector<std::uint64_t>& dims) {
  writeTyped(name, data, dims);
}
void Hdf5File::write(const std::string& name, const std::vector<std::uint8_t>& data,
                     const std::vector<std::uint64_t>& dims) {
  writeTyped(name, data, dims);
}
std::vector<double> Hdf5File::readDoubles(const std::string& name,
                                          std::vector<std::uint64_t>* dims) const {
  return readTyped<double>(name, dims);
}
std::vector<std::int32_t> Hdf5File::readInts(const std::string& name,
                                             std::vector<std::uint64_t>* dims) const {
  return readTyped<std::int32_t>(name, dims);
}
std::vector<std::uint8_t> Hdf5File::readBytes(const std::string& name,
                                              std::vector<std::uint64_t>* dims) const {
  return readTyped<std::uint8_t>(name, dims);
}

namespace {
template <class T>
void writeAttr(hid_t file, const std::string& object, const std::string& name, hid_t memType,
               hid_t fileType, const T* value, const std::function<void(const char*)>& fail) {
  Handle obj(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) fail("cannot open object for attribute");
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), memType, value) < 0) fail("cannot write attribute");
}
} // namespace

void Hdf5File::writeAttribute(const std::string& object, const std::string& name, double value) {
  if (object != "/") ensureParents(object + "/x");
  writeAttr(static_cast<hid_t>(id_), object, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, &value,
            [&](const char* w) { fail(w, object + "@" + name); });
}
void Hdf5File::writeAttribute(const std::string& object, const std::string& name,
                              std::int64_t value) {
  if (object != "/") ensureParents(object + "/x");
  writeAttr(static_cast<hid_t>(id_), object, name, H5T_NATIVE_INT64, H5T_STD_I64LE, &value,
            [&](const char* w) { fail(w, object + "@" + name); });
}
void Hdf5File::writeAttribute(const std::string& object, const std::string& name,
                              const std::string& value) {
  if (object != "/") ensureParents(object + "/x");
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  writeAttr(static_cast<hid_t>(id_), object, name, type.get(), type.get(), value.c_str(),
            [&](const char* w) { fail(w, object + "@" + name); });
}

bool Hdf5File::hasAttribute(const std::string& object, const std::string& name) const {
  if (!exists(object)) return false;
  return H5Aexists_by_name(static_cast<hid_t>(id_), object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {
hid_t openAttr(hid_t file, const std::string& object, const std::string& name) {
  return H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
}

// The number of values an attribute holds (1 for a scalar), -1 if unreadable.
hssize_t attributeValues(hid_t attr) {
  Handle space(H5Aget_space(attr), H5Sclose);
  return space.ok() ? H5Sget_simple_extent_npoints(space.get()) : -1;
}
} // namespace

void Hdf5File::checkScalarNumber(std::int64_t attr, const std::string& object,
                                 const std::string& name) const {
  const hssize_t n = attributeValues(static_cast<hid_t>(attr));
  if (n != 1)
    fail("must be a single number, it holds " + std::to_string(n) + " values: attribute",
         object + "@" + name);
  Handle type(H5Aget_type(static_cast<hid_t>(attr)), H5Tclose);
  const H5T_class_t c = H5Tget_class(type.get());
  if (c != H5T_FLOAT && c != H5T_INTEGER) fail("is not a number: attribute", object + "@" + name);
}

double Hdf5File::readAttributeDouble(const std::string& object, const std::string& name) const {
  Handle attr(openAttr(static_cast<hid_t>(id_), object, name), H5Aclose);
  if (!attr.ok()) fail("missing attribute", object + "@" + name);
  checkScalarNumber(attr.get(), object, name);
  double v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    fail("cannot read attribute", object + "@" + name);
  return v;
}
std::int64_t Hdf5File::readAttributeInt(const std::string& object, const std::string& name) const {
  Handle attr(openAttr(static_cast<hid_t>(id_), object, name), H5Aclose);
  if (!attr.ok()) fail("missing attribute", object + "@" + name);
  checkScalarNumber(attr.get(), object, name);
  std::int64_t v = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0)
    fail("cannot read attribute", object + "@" + name);
  return v;
}
std::string Hdf5File::readAttributeString(const std::string& object,
                                          const std::string& name) const {
  Handle attr(openAttr(static_cast<hid_t>(id_), object, name), H5Aclose);
  if (!attr.ok()) fail("missing attribute", object + "@" + name);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    fail("attribute is not a string", object + "@" + name);
  if (attributeValues(attr.get()) != 1)
    fail("must be a single string: attribute", object + "@" + name);
  if (H5Tis_variable_str(type.get()) > 0) { // written by h5py and other tools
    char* text = nullptr;
    Handle memType(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memType.get(), H5T_VARIABLE);
    if (H5Aread(attr.get(), memType.get(), &text) < 0 || !text)
      fail("cannot read attribute", object + "@" + name);
    std::string v(text);
    H5free_memory(text);
    return v;
  }
  std::string v(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), v.data()) < 0)
    fail("cannot read attribute", object + "@" + name);
  while (!v.empty() && v.back() == '\0')
    v.pop_back();
  return v;
}

} // namespace femxdem::io
