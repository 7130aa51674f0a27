//! \file cad_export_readback.hpp
//! Reads a STEP / IGES file written by write_step / write_iges back with OpenCASCADE's own
//! readers, for the round-trip tests and the benchmark's checks (internal; no OCCT types here).
#pragma once

#include <mercator/spline/bspline.hpp>

#include <filesystem>
#include <span>
#include <vector>

namespace mercator::spline_detail {

struct CadReadback {
  int faces = 0;         //!< faces in the shape read
  bool valid = false;    //!< BRepCheck_Analyzer finds the whole shape valid
  bool bspline = false;  //!< the (first face's) surface is a Geom_BSplineSurface
  int poles_u = 0, poles_v = 0, degree_u = 0, degree_v = 0;
  bool periodic = false;     //!< periodic in u or v
  std::vector<Vec3> points;  //!< the surface (OCCT's evaluator) at each uv asked
  std::vector<int> inside;   //!< per uv: 1 if it lies in the face (its trimming), else 0
};

//! Reads path (STEP by .step/.stp, else IGES), takes the first face (or the only surface) and
//! evaluates its underlying surface at every uv. \throw IOError if the file cannot be read or
//! holds no surface.
[[nodiscard]] CadReadback read_cad_back(const std::filesystem::path& path,
                                        std::span<const Vec2> uv);

//! BRepCheck_Analyzer's verdict on the face write_step / write_iges would write for s and loop.
[[nodiscard]] bool exported_face_is_valid(const BSplineSurface& s, const std::vector<Vec2>& loop);

}  // namespace mercator::spline_detail
