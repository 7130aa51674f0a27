//! \file cad_export_occt.hpp
//! OpenCASCADE helpers of the CAD exporter, shared with its read-back (internal; includes OCCT).
#pragma once

#include <mercator/spline/bspline.hpp>
#include <mercator/spline/cad_export.hpp>

#include <Geom_BSplineSurface.hxx>
#include <Message_SequenceOfPrinters.hxx>
#include <TopoDS_Face.hxx>

#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace mercator::spline_detail {

//! Scope of one exporter call: serializes OCCT's process-wide state (its default messenger and
//! Interface_Static parameters) behind one mutex, detaches the messenger's printers so OCCT prints
//! nothing, and restores the printers and every parameter set through set_static on exit.
class OcctSession {
 public:
  OcctSession();
  ~OcctSession();
  OcctSession(const OcctSession&) = delete;
  OcctSession& operator=(const OcctSession&) = delete;
  //! Interface_Static::SetCVal(name, value) until the end of the scope.
  void set_static(const char* name, const char* value);

 private:
  static std::mutex& mutex();
  std::lock_guard<std::mutex> lock_;
  Message_SequenceOfPrinters saved_printers_;
  std::vector<std::pair<std::string, std::string>> saved_statics_;
};

//! s as OCCT's B-spline surface: the same poles and knots (multiplicity 1), degree 3, not periodic.
[[nodiscard]] Handle(Geom_BSplineSurface) to_occt_surface(const BSplineSurface& s);

//! The face write_step / write_iges export: the whole domain, or bounded by o.trim_loop (checked,
//! made counter-clockwise, one straight pcurve per side, 3D curves to 1e-7 of the net's size).
//! \throw InputError for a bad trim loop or a face OCCT cannot build.
[[nodiscard]] TopoDS_Face exported_face(const BSplineSurface& s, const CadExportOptions& o,
                                        const char* who);

}  // namespace mercator::spline_detail
