// Tests for include/mercator/core/atomic_file.hpp: a failed write never clobbers the target and
// never leaves a temporary file behind.
#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "test_data.hpp"

namespace mercator {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AtomicFile, WritesANewFileAndLeavesNothingElse) {
  const fs::path dir = testing::scratch_dir("atomic-new");
  write_file_atomically(dir / "out.txt", [](std::ostream& os) { os << "hello\n"; });
  EXPECT_EQ(read_all(dir / "out.txt"), "hello\n");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  const fs::path dir = testing::scratch_dir("atomic-replace");
  write_file_atomically(dir / "out.txt", [](std::ostream& os) { os << "old contents, longer"; });
  write_file_atomically(dir / "out.txt", [](std::ostream& os) { os << "new"; });
  EXPECT_EQ(read_all(dir / "out.txt"), "new");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicFile, WriterExceptionLeavesTheOldFileAndIsRethrown) {
  const fs::path dir = testing::scratch_dir("atomic-throw");
  const fs::path target = dir / "mesh.obj";
  write_file_atomically(target, [](std::ostream& os) { os << "original"; });
  EXPECT_THROW(write_file_atomically(target,
                                     [](std::ostream& os) {
                                       os << "partial output that must not survive";
                                       throw std::logic_error("writer failed");
                                     }),
               std::logic_error);
  EXPECT_EQ(read_all(target), "original");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"mesh.obj"});
  // and without an old file, none appears
  EXPECT_THROW(
      write_file_atomically(dir / "fresh.obj", [](std::ostream&) { throw InputError("bad mesh"); }),
      InputError);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"mesh.obj"});
  fs::remove_all(dir);
}

TEST(AtomicFile, StreamFailureIsAnIOError) {
  const fs::path dir = testing::scratch_dir("atomic-badbit");
  const fs::path target = dir / "out.txt";
  write_file_atomically(target, [](std::ostream& os) { os << "original"; });
  try {
    write_file_atomically(target, [](std::ostream& os) {
      os << "x";
      os.setstate(std::ios::badbit);
    });
    FAIL() << "expected IOError";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write " + target.string()), std::string::npos);
  }
  EXPECT_EQ(read_all(target), "original");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicFile, MissingFolderIsNamed) {
  const fs::path dir = testing::scratch_dir("atomic-missing");
  const fs::path missing = dir / "no" / "such";
  try {
    write_file_atomically(missing / "out.txt", [](std::ostream& os) { os << "x"; });
    FAIL() << "expected IOError";
  } catch (const IOError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing));
  fs::remove_all(dir);
}

TEST(AtomicFile, TargetThatIsAFolderIsAnIOError) {
  const fs::path dir = testing::scratch_dir("atomic-folder");
  fs::create_directory(dir / "sub");
  EXPECT_THROW(write_file_atomically(dir / "sub", [](std::ostream& os) { os << "x"; }), IOError);
  EXPECT_TRUE(fs::is_directory(dir / "sub"));
  EXPECT_EQ(entries(dir), std::vector<std::string>{"sub"});
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritableFolderIsAnIOError) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const fs::path dir = testing::scratch_dir("atomic-readonly");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(write_file_atomically(dir / "out.txt", [](std::ostream& os) { os << "x"; }),
               IOError);
  fs::permissions(dir, fs::perms::owner_all);
  EXPECT_TRUE(entries(dir).empty());
  fs::remove_all(dir);
}

TEST(AtomicFile, BinaryBytesSurviveExactly) {
  const fs::path dir = testing::scratch_dir("atomic-binary");
  std::string bytes;
  for (int i = 0; i < 256; ++i) bytes.push_back(static_cast<char>(i));
  write_file_atomically(
      dir / "out.bin", [&](std::ostream& os) { os.write(bytes.data(), bytes.size()); }, true);
  EXPECT_EQ(read_all(dir / "out.bin"), bytes);
  fs::remove_all(dir);
}

TEST(AtomicFile, ConcurrentWritersToOneTargetLeaveOneCompleteFile) {
  const fs::path dir = testing::scratch_dir("atomic-threads");
  const fs::path target = dir / "out.txt";
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (int k = 0; k < 20; ++k)
        write_file_atomically(target, [&](std::ostream& os) {
          os << std::string(10000, static_cast<char>('a' + t));
        });
    });
  for (auto& th : threads) th.join();
  const std::string content = read_all(target);
  ASSERT_EQ(content.size(), 10000u);
  EXPECT_EQ(content, std::string(10000, content[0]));  // one writer's output, whole
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mercator
