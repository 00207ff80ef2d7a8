#include "export_vtk.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "io/export_csv.h"
#include "io/frame_mesh.h"
#include "io/run_schema.h"
#include "io/json_file.h"
#include "io/run_file.h"

namespace nf::viz {
namespace {

namespace fs = std::filesystem;

std::string num(double x) {
  char buf[32];
  auto res = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, res.ptr);
}

// The cells and their constant arrays, built once and shared by every frame's data set.
void add_cells(vtkPolyData* pd, const FrameMesh& c) {
  vtkNew<vtkCellArray> lines, tris, verts;
  for (size_t i = 0; i < c.topology.size();) {
    const int type = c.topology[i];
    if (type == 2) {  // 2 2 a b
      const vtkIdType ids[2] = {c.topology[i + 2], c.topology[i + 3]};
      lines->InsertNextCell(2, ids);
      i += 4;
    } else if (type == 4) {  // 4 a b c
      const vtkIdType ids[3] = {c.topology[i + 1], c.topology[i + 2], c.topology[i + 3]};
      tris->InsertNextCell(3, ids);
      i += 4;
    } else {  // 1 a
      const vtkIdType id = c.topology[i + 1];
      verts->InsertNextCell(1, &id);
      i += 2;
    }
  }
  pd->SetVerts(verts);
  pd->SetLines(lines);
  pd->SetPolys(tris);
}

// vtkPolyData orders its cells verts, lines, polys: FrameMesh lists lines, then the blocks'
// triangles, or only vertices, so the cell order is FrameMesh's.
void add_constant_arrays(vtkPolyData* pd, const FrameMesh& c) {
  vtkNew<vtkIntArray> kind, element;
  kind->SetName("element_kind");
  element->SetName("element");
  for (int i = 0; i < c.n; ++i) {
    kind->InsertNextValue(c.kind[i]);
    element->InsertNextValue(c.element[i]);
  }
  pd->GetCellData()->AddArray(kind);
  pd->GetCellData()->AddArray(element);
  vtkNew<vtkStringArray> names;
  names->SetName("element_kind_names");
  for (const std::string& n : c.kind_names) names->InsertNextValue(n);
  pd->GetFieldData()->AddArray(names);
}

}  // namespace

int export_vtk(const std::string& h5_path, const std::string& out_dir, int every) {
  const RunReader r(h5_path);
  const FrameMesh c = frame_mesh(r);
  const std::vector<double> bpts = body_points(r, c);
  const int nf = r.n_frames(), nn = r.n_nodes(), nv = static_cast<int>(c.body_vertex.size());
  const fs::path vtk_dir = fs::path(out_dir) / "vtk";
  std::error_code ec;
  // A previous export's frames go (another --every would leave a mixed series); nothing else.
  if (fs::is_directory(vtk_dir, ec))
    for (const auto& e : fs::directory_iterator(vtk_dir, ec)) {
      if (is_vtk_frame(e.path().filename().string())) fs::remove(e.path(), ec);
    }
  fs::create_directories(vtk_dir, ec);
  if (ec) throw std::runtime_error(vtk_dir.string() + ": cannot create the folder (" + ec.message() + ")");

  vtkNew<vtkPolyData> pd;
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(nn + nv);
  pd->SetPoints(pts);
  add_cells(pd, c);
  add_constant_arrays(pd, c);
  vtkNew<vtkFloatArray> force;
  force->SetName("force [N]");
  force->SetNumberOfValues(c.n);
  pd->GetCellData()->AddArray(force);

  std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  std::vector<Vec3> x;
  std::vector<float> f;
  int written = 0;
  for (int k = 0; k < nf; ++k) {
    if (k % every != 0 && k != nf - 1) continue;
    r.positions(k, x);
    for (int i = 0; i < nn; ++i) pts->SetPoint(i, x[i].data());
    for (int i = 0; i < nv; ++i) pts->SetPoint(nn + i, bpts.data() + (static_cast<size_t>(k) * nv + i) * 3);
    pts->Modified();
    if (c.n_force > 0) {
      if (c.force == h5::kFramesSegmentForce)
        r.segment_force(k, f);
      else
        r.bar_tension(k, f);
    }
    for (int i = 0; i < c.n; ++i)
      force->SetValue(i,
                      i < c.n_force && i < static_cast<int>(f.size()) ? f[i] : std::numeric_limits<float>::quiet_NaN());
    force->Modified();
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.vtp", k);
    const fs::path file = vtk_dir / name;
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetFileName(file.c_str());
    w->SetInputData(pd);
    w->SetDataModeToAppended();
    w->SetCompressorTypeToZLib();
    if (w->Write() != 1) throw std::runtime_error(file.string() + ": cannot write the file");
    pvd += "    <DataSet timestep=\"" + num(r.frame_time(k)) + "\" part=\"0\" file=\"vtk/" + name + "\"/>\n";
    ++written;
  }
  pvd += "  </Collection>\n</VTKFile>\n";
  write_text_atomic((fs::path(out_dir) / "run.pvd").string(), pvd);
  return written;
}

}  // namespace nf::viz
