#pragma once
// Small owners and checked calls over the HDF5 C API (1.10), shared by run.h5's writer and
// reader and the XDMF views. Every failure becomes std::runtime_error naming the file and
// the object, with the innermost message of HDF5's error stack.
#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

namespace nf::h5util {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer c) : id_(id), close_(c) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  ~Id() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  hid_t release() { return std::exchange(id_, -1); }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// The innermost entry of HDF5's error stack ("file signature not found: ..."), then clears it.
// The innermost entry of HDF5's error stack ("file signature not found: ..."), then clears it.
std::string hdf5_detail();
[[noreturn]] void fail(const std::string& file, const std::string& what);
hid_t check(hid_t id, const std::string& file, const std::string& what);
void check_status(herr_t st, const std::string& file, const std::string& what);
// Hot-path forms: the message is built only on failure, so a good call never allocates.
hid_t check(hid_t id, const std::string& file, const char* what, const std::string& obj);
void check_status(herr_t st, const std::string& file, const char* what, const std::string& obj);
// Switch off HDF5's automatic stack printing: errors are reported by the callers.
void silence_hdf5();
Id vl_string_type();
Id fixed_string_type(size_t n);

void write_attr_string(hid_t obj, const std::string& file, const std::string& name, const std::string& value);
void write_attr_double(hid_t obj, const std::string& file, const std::string& name, double value);
void write_attr_int(hid_t obj, const std::string& file, const std::string& name, int value);
// Fixed-size dataset of any rank (a zero dimension gives an empty dataset).
void write_array(hid_t loc, const std::string& file, const std::string& name, std::vector<hsize_t> dims,
                 hid_t file_type, hid_t mem_type, const void* data);
void write_strings(hid_t loc, const std::string& file, const std::string& name, const std::vector<std::string>& v);
void write_ints(hid_t loc, const std::string& file, const std::string& name, const std::vector<int>& v);
void write_doubles(hid_t loc, const std::string& file, const std::string& name, const std::vector<double>& v);
Id make_group(hid_t loc, const std::string& file, const std::string& name);
// The "units" attribute of the object at path (relative to loc).
void write_units(hid_t loc, const std::string& file, const std::string& path, const char* units);

}  // namespace nf::h5util
