#include "io/xdmf.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "io/frame_mesh.h"
#include "io/h5_util.h"
#include "io/json_file.h"
#include "io/run_file.h"
#include "io/run_schema.h"

namespace nf {
namespace {

using namespace h5util;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Shortest text that reads back to the same double, so frame times match run.h5 exactly.
std::string num(double x) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

// One mapping of a virtual dataset: rows [v0, v0 + rows) of the view take row k of source
// (a (n_f, rows...) dataset of the same file).
void map_row(hid_t dcpl, hid_t vspace, int rank, hsize_t v0, const char* source, const std::vector<int64_t>& src_shape,
             hsize_t k, hsize_t rows, const std::string& file) {
  std::vector<hsize_t> sdims(src_shape.begin(), src_shape.end());
  Id sspace(H5Screate_simple(static_cast<int>(sdims.size()), sdims.data(), nullptr), H5Sclose);
  std::vector<hsize_t> sstart(sdims.size(), 0), scount(sdims);
  sstart[0] = k;
  scount[0] = 1;
  check_status(H5Sselect_hyperslab(sspace.get(), H5S_SELECT_SET, sstart.data(), nullptr, scount.data(), nullptr), file,
               std::string("cannot select a frame of ") + source);
  std::vector<hsize_t> vstart(rank, 0), vcount(rank, 3);
  vstart[0] = v0;
  vcount[0] = rows;
  check_status(H5Sselect_hyperslab(vspace, H5S_SELECT_SET, vstart.data(), nullptr, vcount.data(), nullptr), file,
               "cannot select rows of a view");
  check_status(H5Pset_virtual(dcpl, vspace, ".", source, sspace.get()), file,
               std::string("cannot map a view onto ") + source);
}

// /xdmf/<array>/<k> for every frame: the virtual datasets the index points at.
void write_views(const std::string& h5_path, const FrameMesh& c, const std::vector<double>& bpts, int nf, int nn,
                 const char* force, const std::vector<int64_t>& pos_shape, const std::vector<int64_t>& force_shape) {
  silence_hdf5();
  Id file(check(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), h5_path, "cannot open for writing"), H5Fclose);
  const hid_t f = file.get();
  if (H5Lexists(f, "/xdmf", H5P_DEFAULT) > 0)
    check_status(H5Ldelete(f, "/xdmf", H5P_DEFAULT), h5_path, "cannot replace /xdmf");
  Id g = make_group(f, h5_path, "/xdmf");
  write_attr_string(g.get(), h5_path, "description",
                    "views of /frames for run.xdmf (ParaView, meshio): virtual datasets, one per frame");
  write_ints(g.get(), h5_path, "topology", c.topology);
  write_ints(g.get(), h5_path, "element_kind", c.kind);
  write_ints(g.get(), h5_path, "element", c.element);
  write_strings(g.get(), h5_path, "element_kind_names", c.kind_names);
  const hsize_t nv = c.body_vertex.size();
  write_array(g.get(), h5_path, "body_points", {static_cast<hsize_t>(nf), nv, 3}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
              bpts.data());
  for (const char* d : {"topology", "element_kind", "element", "element_kind_names"})
    write_units(g.get(), h5_path, d, "-");
  write_units(g.get(), h5_path, "body_points", "m");
  Id gp = make_group(g.get(), h5_path, "points"), gf = make_group(g.get(), h5_path, "force");
  const std::vector<int64_t> body_shape{nf, static_cast<int64_t>(nv), 3};
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int k = 0; k < nf; ++k) {
    const std::string name = std::to_string(k);
    {
      hsize_t dims[2] = {static_cast<hsize_t>(nn) + nv, 3};
      Id space(H5Screate_simple(2, dims, nullptr), H5Sclose);
      Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      if (nn > 0) map_row(dcpl.get(), space.get(), 2, 0, h5::kFramesPositions, pos_shape, k, nn, h5_path);
      if (nv > 0) map_row(dcpl.get(), space.get(), 2, nn, "/xdmf/body_points", body_shape, k, nv, h5_path);
      H5Sselect_all(space.get());
      Id d(check(H5Dcreate2(gp.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 h5_path, "cannot create /xdmf/points/" + name),
           H5Dclose);
      write_attr_string(d.get(), h5_path, "units", "m");
    }
    {
      hsize_t dims[1] = {static_cast<hsize_t>(c.n)};
      Id space(H5Screate_simple(1, dims, nullptr), H5Sclose);
      Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      check_status(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_FLOAT, &nan), h5_path, "cannot set the fill value");
      if (c.n_force > 0) map_row(dcpl.get(), space.get(), 1, 0, force, force_shape, k, c.n_force, h5_path);
      H5Sselect_all(space.get());
      Id d(check(H5Dcreate2(gf.get(), name.c_str(), H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                 h5_path, "cannot create /xdmf/force/" + name),
           H5Dclose);
      write_attr_string(d.get(), h5_path, "units", "N");
    }
  }
}

std::string data_item(const std::string& dims, const char* type, int precision, const std::string& h5,
                      const std::string& path) {
  return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"" + type + "\" Precision=\"" + std::to_string(precision) +
         "\" Format=\"HDF\">" + h5 + ":" + path + "</DataItem>";
}

std::string index_text(const FrameMesh& c, const std::vector<double>& times, int nn, const std::string& h5) {
  const int nf = static_cast<int>(times.size());
  const std::string np = std::to_string(nn + static_cast<int>(c.body_vertex.size()));
  std::string kinds;
  for (size_t i = 0; i < c.kind_names.size(); ++i)
    kinds += (i ? ", " : "") + std::to_string(i) + " = " + c.kind_names[i];
  std::ostringstream o;
  o << "<?xml version=\"1.0\" ?>\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n"
    << "    <Information Name=\"element_kind\" Value=\"" << xml_escape(kinds) << "\"/>\n"
    << "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (int k = 0; k < nf && c.n > 0; ++k) {
    const std::string K = std::to_string(k);
    o << "      <Grid Name=\"frame_" << k << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << num(times[k]) << "\"/>\n"
      << "        <Topology TopologyType=\"Mixed\" NumberOfElements=\"" << c.n << "\">"
      << data_item(std::to_string(c.n_topology), "Int", 4, h5, "/xdmf/topology") << "</Topology>\n"
      << "        <Geometry GeometryType=\"XYZ\">" << data_item(np + " 3", "Float", 8, h5, "/xdmf/points/" + K)
      << "</Geometry>\n"
      << "        <Attribute Name=\"force [N]\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Float", 4, h5, "/xdmf/force/" + K) << "</Attribute>\n"
      << "        <Attribute Name=\"element_kind\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Int", 4, h5, "/xdmf/element_kind") << "</Attribute>\n"
      << "        <Attribute Name=\"element\" AttributeType=\"Scalar\" Center=\"Cell\">"
      << data_item(std::to_string(c.n), "Int", 4, h5, "/xdmf/element") << "</Attribute>\n"
      << "        <Attribute Name=\"position [m]\" AttributeType=\"Vector\" Center=\"Node\">"
      << data_item(np + " 3", "Float", 8, h5, "/xdmf/points/" + K) << "</Attribute>\n"
      << "      </Grid>\n";
  }
  o << "    </Grid>\n"
    << "  </Domain>\n"
    << "</Xdmf>\n";
  return o.str();
}

}  // namespace

void write_xdmf(const std::string& xdmf_path, const std::string& h5_path) {
  FrameMesh c;
  std::vector<double> times, bpts;
  int nn = 0;
  const char* force = nullptr;
  std::vector<int64_t> pos_shape, force_shape;
  {
    const RunReader r(h5_path);
    nn = r.n_nodes();
    c = frame_mesh(r);
    force = c.force.c_str();
    times = r.frame_times();
    bpts = body_points(r, c);
    // The sources' real extents: a killed run may hold one extra, partial row.
    pos_shape = r.dataset_shape(h5::kFramesPositions);
    force_shape = r.dataset_shape(force);
  }
  write_views(h5_path, c, bpts, static_cast<int>(times.size()), nn, force, pos_shape, force_shape);
  const std::string name = std::filesystem::path(h5_path).filename().string();
  write_text_atomic(xdmf_path, index_text(c, times, nn, xml_escape(name)));
}

}  // namespace nf
