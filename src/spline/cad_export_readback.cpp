// Reading exported CAD files back with OpenCASCADE (tests and benchmark only).
#include "spline/detail/cad_export_readback.hpp"
#include "spline/detail/cad_export_occt.hpp"

#include <mercator/error.hpp>
#include <mercator/spline/cad_export.hpp>

#include <BRepCheck_Analyzer.hxx>
#include <BRepTopAdaptor_FClass2d.hxx>
#include <BRep_Tool.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_RectangularTrimmedSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Reader.hxx>
#include <STEPControl_Reader.hxx>
#include <TopAbs_State.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>

#include <string>

namespace mercator::spline_detail {
namespace {

TopoDS_Shape read_shape(const std::filesystem::path& path) {
  const std::string ext = path.extension().string();
  const bool step = ext == ".step" || ext == ".stp";
  auto read = [&](auto& reader) {
    if (reader.ReadFile(path.string().c_str()) != IFSelect_RetDone)
      throw IOError("cannot read " + path.string() + " with OpenCASCADE");
    reader.TransferRoots();
    return reader.OneShape();
  };
  if (step) {
    STEPControl_Reader reader;
    return read(reader);
  }
  IGESControl_Reader reader;
  return read(reader);
}

Handle(Geom_Surface) basis_of(Handle(Geom_Surface) surface) {
  while (auto trimmed = Handle(Geom_RectangularTrimmedSurface)::DownCast(surface))
    surface = trimmed->BasisSurface();
  return surface;
}

}  // namespace

CadReadback read_cad_back(const std::filesystem::path& path, std::span<const Vec2> uv) {
  OcctSession session;
  CadReadback back;
  const TopoDS_Shape shape = read_shape(path);
  if (shape.IsNull()) throw IOError(path.string() + " holds no shape");
  back.valid = BRepCheck_Analyzer(shape).IsValid();
  TopoDS_Face first;
  for (TopExp_Explorer it(shape, TopAbs_FACE); it.More(); it.Next()) {
    if (back.faces++ == 0) first = TopoDS::Face(it.Current());
  }
  if (first.IsNull()) throw IOError(path.string() + " holds no face");
  const Handle(Geom_Surface) surface = basis_of(BRep_Tool::Surface(first));
  if (const auto bspline = Handle(Geom_BSplineSurface)::DownCast(surface)) {
    back.bspline = true;
    back.poles_u = bspline->NbUPoles();
    back.poles_v = bspline->NbVPoles();
    back.degree_u = bspline->UDegree();
    back.degree_v = bspline->VDegree();
    back.periodic = bspline->IsUPeriodic() || bspline->IsVPeriodic();
  }
  BRepTopAdaptor_FClass2d classifier(first, 1e-9);
  for (const Vec2& p : uv) {
    const gp_Pnt q = surface->Value(p.x(), p.y());
    back.points.emplace_back(q.X(), q.Y(), q.Z());
    back.inside.push_back(classifier.Perform(gp_Pnt2d(p.x(), p.y())) == TopAbs_IN ? 1 : 0);
  }
  return back;
}

bool exported_face_is_valid(const BSplineSurface& s, const std::vector<Vec2>& loop) {
  OcctSession session;
  return BRepCheck_Analyzer(exported_face(s, CadExportOptions{loop}, "exported_face_is_valid"))
      .IsValid();
}

}  // namespace mercator::spline_detail
