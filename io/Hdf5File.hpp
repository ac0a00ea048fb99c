#pragma once
// A small checked wrapper over the HDF5 C API, shared by batch/ (REV state files) and
// fem/ (results). Every call's status is checked; a failure throws Hdf5Error naming the
// file and the object. Files opened for writing go to "<path>.part" and only become
// "<path>" on commit(): a run that dies mid-write never leaves a file that looks complete.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::io {

class Hdf5Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

class Hdf5File {
public:
  enum class Mode { Read, Write };

  // Write: creates "<path>.part" (truncating); call commit() to publish it as <path>.
  static Hdf5File create(const std::string& path);
  // Read: opens an existing, complete file read-only.
  static Hdf5File openRead(const std::string& path);
  // Write, going on with "<path>.part" as it is (a file create() began, e.g. copied back
  // from a checkpoint); commit() publishes it as <path>.
  static Hdf5File openAppend(const std::string& path);

  Hdf5File(Hdf5File&& other) noexcept;
  Hdf5File& operator=(Hdf5File&& other) noexcept;
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  ~Hdf5File(); // a write file never committed is removed

  const std::string& path() const { return path_; }

  // Groups are created on demand by the writers ("/a/b/c" creates /a and /a/b).
  void createGroup(const std::string& name);
  bool exists(const std::string& name) const;

  // Datasets: row-major data with the given dimensions (product must equal size).
  void write(const std::string& name, const std::vector<double>& data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& name, const std::vector<std::int32_t>& data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& name, const std::vector<std::uint8_t>& data,
             const std::vector<std::uint64_t>& dims);
  void write(const std::string& name, const std::vector<double>& data) {
    write(name, data, {data.size()});
  }
  void write(const std::string& name, const std::vector<std::int32_t>& data) {
    write(name, data, {data.size()});
  }
  void write(const std::string& name, const std::vector<std::uint8_t>& data) {
    write(name, data, {data.size()});
  }

  // Readers check the stored type class and return dims through the optional pointer.
  std::vector<double> readDoubles(const std::string& name,
                                  std::vector<std::uint64_t>* dims = nullptr) const;
  std::vector<std::int32_t> readInts(const std::string& name,
                                     std::vector<std::uint64_t>* dims = nullptr) const;
  std::vector<std::uint8_t> readBytes(const std::string& name,
                                      std::vector<std::uint64_t>* dims = nullptr) const;

  // Scalar attributes on a group or dataset ("/" for the root).
  void writeAttribute(const std::string& object, const std::string& name, double value);
  void writeAttribute(const std::string& object, const std::string& name, std::int64_t value);
  void writeAttribute(const std::string& object, const std::string& name, const std::string& value);
  double readAttributeDouble(const std::string& object, const std::string& name) const;
  std::int64_t readAttributeInt(const std::string& object, const std::string& name) const;
  std::string readAttributeString(const std::string& object, const std::string& name) const;
  bool hasAttribute(const std::string& object, const std::string& name) const;

  // Writes every buffer to the file, so that a copy of it made now is a complete HDF5 file.
  void flush();
  const std::string& openedPath() const { return openedPath_; }

  // Flushes, closes and renames "<path>.part" to <path>. Write mode only.
  void commit();

private:
  Hdf5File(std::string path, std::string openedPath, std::int64_t id, Mode mode);
  void close() noexcept;
  template <class T>
  void writeTyped(const std::string& name, const std::vector<T>& data,
                  const std::vector<std::uint64_t>& dims);
  template <class T>
  std::vector<T> readTyped(const std::string& name, std::vector<std::uint64_t>* dims) const;
  void ensureParents(const std::string& name);
  [[noreturn]] void fail(const std::string& what, const std::string& object) const;
  [[noreturn]] void failWrite() const; // a flush or close of a write file failed
  // Throws unless the attribute (an open attribute id) holds exactly one number.
  void checkScalarNumber(std::int64_t attr, const std::string& object,
                         const std::string& name) const;

  std::string path_;
  std::string openedPath_;
  std::int64_t id_ = -1;
  Mode mode_ = Mode::Read;
};

} // namespace femxdem::io
