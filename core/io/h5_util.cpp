#include "io/h5_util.h"

#include <stdexcept>

namespace nf::h5util {

std::string hdf5_detail() {
  struct Last {
    std::string text;
  } last;
  auto walk = [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
    auto* l = static_cast<Last*>(data);
    char minor[256] = {0};
    H5Eget_msg(e->min_num, nullptr, minor, sizeof minor);
    l->text = std::string(minor);
    if (e->desc && *e->desc) l->text += (l->text.empty() ? "" : ": ") + std::string(e->desc);
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, walk, &last);
  H5Eclear2(H5E_DEFAULT);
  return last.text;
}

[[noreturn]] void fail(const std::string& file, const std::string& what) {
  std::string detail = hdf5_detail();
  throw std::runtime_error(file + ": " + what + (detail.empty() ? "" : " (HDF5: " + detail + ")"));
}

hid_t check(hid_t id, const std::string& file, const std::string& what) {
  if (id < 0) fail(file, what);
  return id;
}
void check_status(herr_t st, const std::string& file, const std::string& what) {
  if (st < 0) fail(file, what);
}
// Hot-path forms: the message is built only on failure, so a good call never allocates.
hid_t check(hid_t id, const std::string& file, const char* what, const std::string& obj) {
  if (id < 0) fail(file, std::string(what) + " " + obj);
  return id;
}
void check_status(herr_t st, const std::string& file, const char* what, const std::string& obj) {
  if (st < 0) fail(file, std::string(what) + " " + obj);
}

// Switch off HDF5's automatic stack printing: we report errors ourselves.
void silence_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

Id vl_string_type() {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

Id fixed_string_type(size_t n) {
  Id t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), n);
  H5Tset_strpad(t.get(), H5T_STR_NULLTERM);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

// ---- writing helpers (only before SWMR starts) ----

void write_attr_string(hid_t obj, const std::string& file, const std::string& name, const std::string& value) {
  Id type = vl_string_type();
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(check(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
             "cannot create attribute " + name),
       H5Aclose);
  const char* p = value.c_str();
  check_status(H5Awrite(a.get(), type.get(), &p), file, "cannot write attribute " + name);
}

void write_attr_double(hid_t obj, const std::string& file, const std::string& name, double value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(check(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
             "cannot create attribute " + name),
       H5Aclose);
  check_status(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), file, "cannot write attribute " + name);
}

void write_attr_int(hid_t obj, const std::string& file, const std::string& name, int value) {
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(check(H5Acreate2(obj, name.c_str(), H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
             "cannot create attribute " + name),
       H5Aclose);
  check_status(H5Awrite(a.get(), H5T_NATIVE_INT, &value), file, "cannot write attribute " + name);
}

// Fixed-size dataset of any rank (a zero dimension gives an empty dataset).
void write_array(hid_t loc, const std::string& file, const std::string& name, std::vector<hsize_t> dims,
                 hid_t file_type, hid_t mem_type, const void* data) {
  Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Id d(check(H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file,
             "cannot create dataset " + name),
       H5Dclose);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  if (n > 0)
    check_status(H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file,
                 "cannot write dataset " + name);
}

void write_strings(hid_t loc, const std::string& file, const std::string& name, const std::vector<std::string>& v) {
  std::vector<const char*> p(v.size());
  for (size_t i = 0; i < v.size(); ++i) p[i] = v[i].c_str();
  Id type = vl_string_type();
  write_array(loc, file, name, {v.size()}, type.get(), type.get(), p.data());
}

void write_ints(hid_t loc, const std::string& file, const std::string& name, const std::vector<int>& v) {
  write_array(loc, file, name, {v.size()}, H5T_STD_I32LE, H5T_NATIVE_INT, v.data());
}

void write_doubles(hid_t loc, const std::string& file, const std::string& name, const std::vector<double>& v) {
  write_array(loc, file, name, {v.size()}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data());
}

Id make_group(hid_t loc, const std::string& file, const std::string& name) {
  return Id(
      check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), file, "cannot create group " + name),
      H5Gclose);
}

void write_units(hid_t loc, const std::string& file, const std::string& path, const char* units) {
  Id o(check(H5Oopen(loc, path.c_str(), H5P_DEFAULT), file, "cannot open " + path), H5Oclose);
  write_attr_string(o.get(), file, "units", units);
}

}  // namespace nf::h5util
