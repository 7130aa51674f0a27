// STEP / IGES export of a uniform bicubic B-spline surface through OpenCASCADE: a
// Geom_BSplineSurface with the knots as they are (multiplicity 1, not clamped, not periodic),
// one face over the whole domain or bounded by a parameter-space polygon.
#include "spline/detail/cad_export_occt.hpp"

#include "spline/detail/surface_output_check.hpp"

#include <mercator/error.hpp>
#include <mercator/spline/cad_export.hpp>

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeVertex.hxx>
#include <BRepBuilderAPI_MakeWire.hxx>
#include <BRepLib.hxx>
#include <GCE2d_MakeSegment.hxx>
#include <Geom_BSplineSurface.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Writer.hxx>
#include <IGESData_IGESWriter.hxx>
#include <IGESSelect_WorkLibrary.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <STEPControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <utility>

namespace mercator {
namespace spline_detail {

OcctSession::OcctSession() : lock_(mutex()) {
  const Handle(Message_Messenger)& messenger = Message::DefaultMessenger();
  saved_printers_ = messenger->Printers();
  messenger->ChangePrinters().Clear();
}

OcctSession::~OcctSession() {
  for (auto& [name, value] : saved_statics_) Interface_Static::SetCVal(name.c_str(), value.c_str());
  Message::DefaultMessenger()->ChangePrinters() = saved_printers_;
}

void OcctSession::set_static(const char* name, const char* value) {
  const char* old = Interface_Static::CVal(name);
  if (old != nullptr) saved_statics_.emplace_back(name, old);
  Interface_Static::SetCVal(name, value);
}

std::mutex& OcctSession::mutex() {
  static std::mutex m;
  return m;
}

Handle(Geom_BSplineSurface) to_occt_surface(const BSplineSurface& s) {
  TColgp_Array2OfPnt poles(1, s.size_u, 1, s.size_v);
  for (int i = 0; i < s.size_u; ++i)
    for (int j = 0; j < s.size_v; ++j) {
      const Vec3& c = s.control(i, j);
      poles.SetValue(i + 1, j + 1, gp_Pnt(c.x(), c.y(), c.z()));
    }
  // OCCT's (distinct knot, multiplicity) form: every knot of ours is distinct, multiplicity 1;
  // the sum of multiplicities is then poles + degree + 1, as OCCT requires.
  auto knots = [](const std::vector<double>& k) {
    TColStd_Array1OfReal values(1, static_cast<int>(k.size()));
    for (std::size_t a = 0; a < k.size(); ++a) values.SetValue(static_cast<int>(a) + 1, k[a]);
    return values;
  };
  auto ones = [](std::size_t count) {
    TColStd_Array1OfInteger mults(1, static_cast<int>(count));
    mults.Init(1);
    return mults;
  };
  return new Geom_BSplineSurface(poles, knots(s.knots_u), knots(s.knots_v), ones(s.knots_u.size()),
                                 ones(s.knots_v.size()), BSplineSurface::degree,
                                 BSplineSurface::degree, false, false);
}

}  // namespace spline_detail

namespace {

using spline_detail::OcctSession;

double cross2(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r, double orient) {
    return orient == 0.0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(a, b, c, d1) || on(a, b, d, d2) || on(c, d, a, d3) || on(c, d, b, d4);
}

//! The loop without repeated consecutive points (nor a closing repeat of the first), counter-
//! clockwise, clamped into the domain (points within 1e-9 of its size outside it are moved onto
//! it). \throw InputError if fewer than 3 points remain, a point is not finite or lies outside the
//! domain, the area is zero or two non-adjacent edges meet.
std::vector<Vec2> checked_trim_loop(const std::vector<Vec2>& loop, const BSplineSurface& s,
                                    const char* who) {
  const double slack = 1e-9 * std::max(s.u_max() - s.u_min(), s.v_max() - s.v_min());
  std::vector<Vec2> out;
  out.reserve(loop.size());
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const Vec2& p = loop[k];
    if (!p.allFinite())
      throw InputError(std::string(who) + ": trim_loop point " + std::to_string(k) +
                       " is not finite");
    if (p.x() < s.u_min() - slack || p.x() > s.u_max() + slack || p.y() < s.v_min() - slack ||
        p.y() > s.v_max() + slack)
      throw InputError(std::string(who) + ": trim_loop point " + std::to_string(k) +
                       " lies outside the surface's domain; pass a loop inside it");
    const Vec2 q(std::clamp(p.x(), s.u_min(), s.u_max()), std::clamp(p.y(), s.v_min(), s.v_max()));
    if (out.empty() || q != out.back()) out.push_back(q);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (out.size() < 3)
    throw InputError(std::string(who) + ": trim_loop needs at least 3 distinct points");
  double area = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) area += cross2(out[k], out[(k + 1) % out.size()]);
  if (!(std::abs(area) > 0.0)) throw InputError(std::string(who) + ": trim_loop encloses no area");
  if (area < 0.0) std::reverse(out.begin(), out.end());  // outer wire counter-clockwise
  const std::size_t n = out.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 2; b < n; ++b) {
      if (a == 0 && b == n - 1) continue;  // adjacent through the closing edge
      if (segments_cross(out[a], out[a + 1], out[b], out[(b + 1) % n]))
        throw InputError(std::string(who) + ": trim_loop edges " + std::to_string(a) + " and " +
                         std::to_string(b) + " meet; pass a simple polygon");
    }
  return out;
}

//! The face bounded by the polygon: one edge per side with a straight pcurve, 3D curves
//! approximated to 1e-7 of the control net's size.
TopoDS_Face trimmed_face(const Handle(Geom_BSplineSurface) & surface, const std::vector<Vec2>& loop,
                         double size) {
  std::vector<TopoDS_Vertex> vertices;
  vertices.reserve(loop.size());
  for (const Vec2& p : loop)
    vertices.push_back(BRepBuilderAPI_MakeVertex(surface->Value(p.x(), p.y())).Vertex());
  BRepBuilderAPI_MakeWire wire;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const std::size_t next = (k + 1) % loop.size();
    const Handle(Geom2d_TrimmedCurve) segment =
        GCE2d_MakeSegment(gp_Pnt2d(loop[k].x(), loop[k].y()),
                          gp_Pnt2d(loop[next].x(), loop[next].y()))
            .Value();
    BRepBuilderAPI_MakeEdge edge(segment, surface, vertices[k], vertices[next]);
    if (!edge.IsDone())
      throw InputError("write_step/write_iges: trim_loop edge " + std::to_string(k) +
                       " could not be built; remove near-duplicate points");
    wire.Add(edge.Edge());
  }
  if (!wire.IsDone()) throw InputError("write_step/write_iges: the trim_loop wire is not closed");
  BRepBuilderAPI_MakeFace face(surface, wire.Wire(), true);
  if (!face.IsDone())
    throw InputError("write_step/write_iges: the trimmed face could not be built");
  BRepLib::BuildCurves3d(face.Face(), 1e-7 * size);
  return face.Face();
}

double control_net_size(const BSplineSurface& s) {
  Vec3 lo = s.control_points.front(), hi = lo;
  for (const Vec3& c : s.control_points) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  return std::max((hi - lo).norm(), 1e-300);
}

}  // namespace

TopoDS_Face spline_detail::exported_face(const BSplineSurface& s, const CadExportOptions& o,
                                         const char* who) {
  const Handle(Geom_BSplineSurface) surface = spline_detail::to_occt_surface(s);
  if (o.trim_loop.empty()) {
    BRepBuilderAPI_MakeFace face(surface, 1e-7 * control_net_size(s));
    if (!face.IsDone())
      throw InputError(std::string(who) + ": OpenCASCADE could not build the face");
    return face.Face();
  }
  return trimmed_face(surface, checked_trim_loop(o.trim_loop, s, who), control_net_size(s));
}

namespace {

//! `.<name>.tmp-<pid>-<counter><ext>` beside path (same file system, so rename is atomic).
std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  if (!std::filesystem::is_directory(folder))
    throw IOError("cannot write " + path.string() + ": folder " + folder.string() +
                  " does not exist");
  if (std::filesystem::is_directory(path))
    throw IOError("cannot write " + path.string() + ": it is a folder");
  std::ostringstream name;
  name << '.' << path.filename().string() << ".tmp-" << ::getpid() << '-' << counter++
       << path.extension().string();
  return folder / name.str();
}

//! Runs write(temporary) and renames the temporary over path; removes it on any failure.
template <class Write>
void write_via_temporary(const std::filesystem::path& path, Write&& write) {
  const std::filesystem::path temporary = temporary_beside(path);
  try {
    if (!write(temporary) || !std::filesystem::exists(temporary))
      throw IOError("cannot write " + path.string() + ": OpenCASCADE's writer failed");
    std::error_code error;
    std::filesystem::rename(temporary, path, error);
    if (error) throw IOError("cannot write " + path.string() + ": " + error.message());
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

template <class Body>
void guard_occt(const char* who, Body&& body) {
  try {
    body();
  } catch (const Standard_Failure& failure) {
    throw InputError(std::string(who) + ": OpenCASCADE failed: " + failure.GetMessageString());
  }
}

}  // namespace

void write_step(const std::filesystem::path& path, const BSplineSurface& s,
                const CadExportOptions& o) {
  spline_detail::check_surface(s, "write_step");
  OcctSession session;
  guard_occt("write_step", [&] {
    const TopoDS_Face face = spline_detail::exported_face(s, o, "write_step");
    session.set_static("write.step.schema", "AP214IS");
    STEPControl_Writer writer;
    if (writer.Transfer(face, STEPControl_AsIs) != IFSelect_RetDone)
      throw InputError("write_step: OpenCASCADE could not translate the face to STEP");
    write_via_temporary(path, [&](const std::filesystem::path& temporary) {
      return writer.Write(temporary.string().c_str()) == IFSelect_RetDone;
    });
  });
}

void write_iges(const std::filesystem::path& path, const BSplineSurface& s,
                const CadExportOptions& o) {
  spline_detail::check_surface(s, "write_iges");
  OcctSession session;
  guard_occt("write_iges", [&] {
    IGESControl_Writer writer("MM", 0);  // mode 0: faces (entity 144 over 128 when trimmed)
    if (o.trim_loop.empty()) {
      // the plain surface: one rational B-spline surface entity 128
      if (!writer.AddGeom(spline_detail::to_occt_surface(s)))
        throw InputError("write_iges: OpenCASCADE could not translate the surface to IGES");
    } else if (!writer.AddShape(spline_detail::exported_face(s, o, "write_iges"))) {
      throw InputError("write_iges: OpenCASCADE could not translate the face to IGES");
    }
    writer.ComputeModel();
    // IGESControl_Writer::Write with 17 significant digits instead of its default 9 (which
    // moves a coordinate of 100 by up to 5e-8): the same IGESData_IGESWriter steps it takes
    IGESData_IGESWriter iges(writer.Model());
    iges.FloatWriter().SetFormat("%.17G");
    iges.SendModel(IGESSelect_WorkLibrary::DefineProtocol());
    write_via_temporary(path, [&](const std::filesystem::path& temporary) {
      std::ofstream out(temporary, std::ios::binary);
      return out && iges.Print(out) && out.flush();
    });
  });
}

}  // namespace mercator
