// Every shared test mesh, read through read_mesh, has the topology that
// ../shared/data/README.md lists (an independent table, copied here by hand).
#include <mercator/core/topology.hpp>
#include <mercator/io/mesh_io.hpp>

#include "test_data.hpp"

#include <gtest/gtest.h>

using namespace mercator;
using namespace mercator::testing;

namespace {

struct Expected {
  const char* file;
  std::size_t vertices, faces, boundary_loops;
  int genus;
};

// /work/shared/data/README.md, table "meshes/".
constexpr Expected kTable[] = {
    {"bunny00.off", 37706, 75408, 0, 0},
    {"camel.off", 9770, 19536, 0, 0},
    {"cow.off", 2904, 5804, 0, 0},
    {"eight.off", 315, 634, 0, 2},
    {"elephant.off", 2775, 5558, 0, 3},
    {"elk.off", 1645, 3290, 0, 1},
    {"fandisk.off", 6475, 12946, 0, 0},
    {"hand.off", 1197, 2390, 0, 0},
    {"head.off", 1487, 2918, 3, 0},
    {"holes.off", 4291, 8288, 7, 0},
    {"knot1.off", 3200, 6400, 0, 1},
    {"lion-head.off", 8356, 16674, 1, 0},
    {"mesh_with_border.off", 548, 1014, 1, 0},
    {"mushroom.off", 2337, 4608, 1, 0},
    {"nefertiti.off", 299, 562, 1, 0},
    {"patch-01.off", 735, 1396, 1, 0},
    {"pig.off", 468, 891, 7, 0},
    {"sphere966.off", 926, 1848, 0, 0},
    {"three_peaks.off", 1907, 3671, 1, 0},
};

class DataTopology : public ::testing::TestWithParam<Expected> {};

TEST_P(DataTopology, MatchesTheReadmeTable) {
  const Expected& e = GetParam();
  const auto read = read_mesh(mesh_path(e.file));
  EXPECT_EQ(read.mesh.number_of_vertices(), e.vertices);
  EXPECT_EQ(read.mesh.number_of_faces(), e.faces);
  EXPECT_EQ(boundary_loops(read.mesh).size(), e.boundary_loops);
  EXPECT_EQ(genus(read.mesh), e.genus);
  EXPECT_EQ(connected_components(read.mesh), 1);
  // Euler-Poincare for one component: V - E + F = 2 - 2g - b.
  EXPECT_EQ(euler_characteristic(read.mesh), 2 - 2 * e.genus - static_cast<int>(e.boundary_loops));
}

INSTANTIATE_TEST_SUITE_P(SharedMeshes, DataTopology, ::testing::ValuesIn(kTable),
                         [](const auto& param_info) {
                           std::string name = param_info.param.file;
                           name = name.substr(0, name.size() - 4);
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

}  // namespace
