// Tests of include/mercator/io/point_cloud_io.hpp.
#include <mercator/io/point_cloud_io.hpp>

#include "io/io_test_util.hpp"
#include "test_data.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <atomic>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace mercator;
using namespace mercator::testing;

namespace {

class PointCloudIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_dir(std::string("io-pc-") +
                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name, std::string_view content) {
    const fs::path p = dir_ / name;
    write_bytes(p, content);
    return p;
  }
  fs::path dir_;
};

//! The shortest text that reads back as x.
std::string fmt_exact(double x) {
  char buffer[32];
  return {buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr};
}

}  // namespace

TEST(PointCloudData, CountsMatchTheReadme) {
  struct Row {
    const char* file;
    std::size_t points;
    bool normals;
  };
  // ../shared/data/README.md, table "points/".
  for (const Row& r : {Row{"kitten.xyz", 5210, true}, Row{"sphere_20k.xyz", 21000, false},
                       Row{"oni.pwn", 1435, true}, Row{"half.xyz", 325, false}}) {
    const auto cloud = read_point_cloud(points_path(r.file));
    EXPECT_EQ(cloud.points.size(), r.points) << r.file;
    EXPECT_EQ(cloud.normals.size(), r.normals ? r.points : 0u) << r.file;
    // Columns 4-6 really are unit normals.
    for (const auto& n : cloud.normals) ASSERT_NEAR(std::sqrt(n.squared_length()), 1.0, 1e-3);
  }
  // sphere_20k is a noisy unit sphere around the origin (radii within 0.84 .. 1.19).
  const auto sphere = read_point_cloud(points_path("sphere_20k.xyz"));
  for (const auto& p : sphere.points) {
    ASSERT_NEAR(std::sqrt(CGAL::squared_distance(p, Point3(0, 0, 0))), 1.0, 0.2);
  }
}

TEST_F(PointCloudIo, ThreeAndSixColumnsWithComments) {
  const auto three = read_point_cloud(file("a.xyz", "# header\n1 2 3\n\n4.5 -5 6e-3 # note\n"));
  ASSERT_EQ(three.points.size(), 2u);
  EXPECT_EQ(three.points[1], Point3(4.5, -5, 6e-3));
  EXPECT_TRUE(three.normals.empty());
  const auto six = read_point_cloud(file("b.xyz", "1 2 3 0 0 1\r\n4 5 6 1 0 0\r\n"));
  ASSERT_EQ(six.normals.size(), 2u);
  EXPECT_EQ(six.normals[1], Vector3(1, 0, 0));
  EXPECT_EQ(six.points[1], Point3(4, 5, 6));
}

TEST_F(PointCloudIo, Errors) {
  expect_error<IOError>([&] { (void)read_point_cloud(dir_ / "none.xyz"); }, {"none.xyz"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("e.xyz", "")); }, {"e.xyz", "empty"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("c.xyz", "# only\n")); },
                           {"c.xyz", "no points"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("m.xyz", "1 2 3\n1 2 3 0 0 1\n")); },
                           {"m.xyz", "line 2", "columns"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("b.xyz", "1 2 3\n\n1 2 x\n")); },
                           {"b.xyz", "line 3", "'x'"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("f.xyz", "1 2\n")); },
                           {"f.xyz", "line 1", "2 columns"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("n.xyz", "1 2 3\nnan 0 0\n")); },
                           {"n.xyz", "line 2", "non-finite"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("p.pwn", "1 2 3\n")); },
                           {"p.pwn", "6 columns"});
  expect_error<InputError>([&] { (void)read_point_cloud(file("p.txt", "1 2 3\n")); }, {"p.txt"});
  expect_error<InputError>(
      [&] {
        (void)read_point_cloud(file("t.ply",
                                    "ply\nformat ascii 1.0\nelement vertex 3\n"
                                    "property float x\nproperty float y\n"
                                    "property float z\nend_header\n1 2 3\n"));
      },
      {"t.ply", "header says 3 vertices, file has 1"});
}

TEST_F(PointCloudIo, WriteReadRoundTripsExactly) {
  PointCloud cloud;
  for (int i = 0; i < 50; ++i) {
    cloud.points.emplace_back(std::sin(i) / 3.0, std::cos(i * 0.7) * 1e5, i * 1e-9);
    cloud.normals.emplace_back(std::cos(i), 0.5, -std::sin(i) / 7.0);
  }
  for (const char* name : {"a.xyz", "a.pwn", "a.ply"}) {
    write_point_cloud(dir_ / name, cloud);
    const auto back = read_point_cloud(dir_ / name);
    EXPECT_EQ(back.points, cloud.points) << name;
    EXPECT_EQ(back.normals, cloud.normals) << name;
  }
  PointCloud bare;
  bare.points = cloud.points;
  write_point_cloud(dir_ / "b.xyz", bare);
  write_point_cloud(dir_ / "b.ply", bare);
  EXPECT_EQ(read_point_cloud(dir_ / "b.xyz").points, bare.points);
  EXPECT_TRUE(read_point_cloud(dir_ / "b.ply").normals.empty());
  EXPECT_THROW(write_point_cloud(dir_ / "b.pwn", bare), InputError);
  PointCloud bad = cloud;
  bad.normals.pop_back();
  EXPECT_THROW(write_point_cloud(dir_ / "c.xyz", bad), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "c.xyz"));
}

// Texts of 2 MiB and more are parsed in pieces in parallel: the points in file order, and errors
// with the file's line numbers (not the piece's), in the last piece or across pieces.
TEST_F(PointCloudIo, LargeTextsInPiecesKeepOrderAndLineNumbers) {
  constexpr int kLines = 60000;  // about 3.6 MB: four pieces
  std::string text = "# a large cloud\n", normals_text;
  std::vector<Point3> expected;
  for (int i = 0; i < kLines; ++i) {
    const Point3 p(std::sin(i) / 3.0, std::cos(i * 0.7) * 1e5, i * 1e-9);
    expected.push_back(p);
    std::string line = fmt_exact(p.x()) + " " + fmt_exact(p.y()) + " " + fmt_exact(p.z());
    text += line + (i % 1000 == 0 ? "  # note\n\n" : "\n");
    normals_text += line + " 0 0 1\n";
  }
  ASSERT_GT(text.size(), 3u << 20);
  EXPECT_EQ(read_point_cloud(file("big.xyz", text)).points, expected);
  const PointCloud six = read_point_cloud(file("big6.xyz", normals_text));
  EXPECT_EQ(six.points, expected);
  ASSERT_EQ(six.normals.size(), expected.size());
  EXPECT_EQ(six.normals.back(), Vector3(0, 0, 1));
  // line 1 is the comment, then 60 blank lines after the notes before the end
  const std::string last = std::to_string(kLines + 1 + kLines / 1000 + 1);
  expect_error<InputError>([&] { (void)read_point_cloud(file("bad.xyz", text + "1 2 x\n")); },
                           {"bad.xyz", "line " + last, "'x'"});
  expect_error<InputError>(
      [&] { (void)read_point_cloud(file("mixed.xyz", text + "1 2 3 0 0 1\n")); },
      {"mixed.xyz", "line " + last + " has 6 columns, line 2 has 3"});
}

// A named pipe has no size to read up front: the reader grows its buffer as the bytes come.
TEST_F(PointCloudIo, ReadsAPipeWhoseSizeIsUnknown) {
  std::string text;
  std::vector<Point3> expected;
  for (int i = 0; i < 5000; ++i) {  // ~150 KB: the buffer grows from one byte more than once
    const Point3 p(i * 0.25, std::sin(i), -1.0 / (i + 1));
    expected.push_back(p);
    text += fmt_exact(p.x()) + " " + fmt_exact(p.y()) + " " + fmt_exact(p.z()) + "\n";
  }
  const fs::path pipe = dir_ / "pipe.xyz";
  ASSERT_EQ(mkfifo(pipe.c_str(), 0600), 0);
  std::atomic<bool> written = false;
  std::thread writer([&] {
    write_bytes(pipe, text);
    written = true;
  });
  PointCloud cloud;
  try {
    cloud = read_point_cloud(pipe);
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
    // Release the writer, whether it waits for a reader to open the FIFO or writes into it.
    const int fd = open(pipe.c_str(), O_RDONLY | O_NONBLOCK);
    char sink[4096];
    while (fd >= 0 && !written) {
      if (read(fd, sink, sizeof sink) <= 0) std::this_thread::yield();
    }
    if (fd >= 0) close(fd);
  }
  writer.join();  // on every path: a joinable thread destroyed while unwinding aborts the binary
  EXPECT_EQ(cloud.points, expected);
}

// From 262 144 points on the writer formats blocks of them in parallel: the bytes must be those
// of the serial loop written out here, on all threads and on one, over 17 blocks, the last partial.
TEST_F(PointCloudIo, BigCloudsAreWrittenAsByASerialLoop) {
  PointCloud cloud;
  cloud.points.reserve(270000);
  std::string expected;
  expected.reserve(270000 * 48);
  for (int i = 0; i < 270000; ++i) {
    cloud.points.emplace_back(i / 7.0, std::sin(i) * 1e-3, -i * 1e9);
    const Point3& p = cloud.points.back();
    expected.append(fmt_exact(p.x())).append(" ").append(fmt_exact(p.y())).append(" ");
    expected.append(fmt_exact(p.z())).append("\n");
  }
  const auto bytes_of = [](const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes(fs::file_size(path), '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
  };
  write_point_cloud(dir_ / "all.xyz", cloud);
  EXPECT_TRUE(bytes_of(dir_ / "all.xyz") == expected);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    write_point_cloud(dir_ / "one.xyz", cloud);
  }
  EXPECT_TRUE(bytes_of(dir_ / "one.xyz") == expected);
}
