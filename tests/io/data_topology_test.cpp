// Every shared test mesh, read through read_mesh, has the topology that
// ../shared/data/README.md lists (the table of test_data.hpp, copied there by hand).
#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>

#include "test_data.hpp"

#include <gtest/gtest.h>

using namespace mercator;
using namespace mercator::testing;

namespace {

class DataTopology : public ::testing::TestWithParam<SharedMesh> {};

TEST_P(DataTopology, MatchesTheReadmeTable) {
  const SharedMesh& e = GetParam();
  const auto read = read_mesh(mesh_path(e.name));
  EXPECT_EQ(read.mesh.number_of_vertices(), e.vertices);
  EXPECT_EQ(read.mesh.number_of_faces(), e.faces);
  EXPECT_EQ(boundary_loops(read.mesh).size(), e.loops);
  EXPECT_EQ(genus(read.mesh), e.genus);
  EXPECT_EQ(connected_components(read.mesh), 1);
  // Euler-Poincare for one component: V - E + F = 2 - 2g - b.
  EXPECT_EQ(euler_characteristic(read.mesh), 2 - 2 * e.genus - static_cast<int>(e.loops));
}

INSTANTIATE_TEST_SUITE_P(SharedMeshes, DataTopology, ::testing::ValuesIn(shared_meshes()),
                         [](const auto& param_info) {
                           std::string name = param_info.param.name;
                           name = name.substr(0, name.size() - 4);
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
