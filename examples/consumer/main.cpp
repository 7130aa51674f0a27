// Reads a disc-topology mesh, maps it to the plane with mercator's default linear
// parameterization (thesis 1.2) and writes the mesh with its UVs as OBJ.
// Usage: mercator_consumer IN.(off|obj|ply|stl) OUT.obj
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>
#include <mercator/param/linear.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s IN.off OUT.obj\n", argv[0]);
    return 2;
  }
  try {
    const mercator::SurfaceMesh mesh = mercator::read_mesh(argv[1]).mesh;
    const mercator::Parameterization p = mercator::parameterize_linear(mesh);
    mercator::WriteMeshOptions out;
    out.uv = &p.uv;
    mercator::write_mesh(argv[2], mesh, out);
    std::printf("%zu vertices, %zu faces, solver %s, residual %.3g\n", mesh.number_of_vertices(),
                mesh.number_of_faces(), p.stats.method.c_str(), p.stats.residual);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mercator_consumer: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
