// Runs the real mercator binary and captures exit code, stdout and stderr.
#pragma once

#include "test_data.hpp"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace mercator::testing {

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
  //! stderr split into lines (without the trailing newline).
  [[nodiscard]] std::vector<std::string> err_lines() const {
    std::vector<std::string> lines;
    std::istringstream in(err);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
};

inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

//! The shell line `cd CWD && WORDS... >OUT 2>ERR`, every word quoted. Appended piece by piece:
//! `"literal" + std::string&&` trips GCC 12's -Wstringop-overflow.
inline std::string shell_line(const std::filesystem::path& cwd,
                              const std::vector<std::string>& words,
                              const std::filesystem::path& out, const std::filesystem::path& err) {
  std::string cmd = "cd ";
  const auto append = [&cmd](const char* separator, const std::string& word) {
    cmd += separator;
    cmd += shell_quote(word);
  };
  append("", cwd.string());
  const char* separator = " && ";
  for (const std::string& w : words) {
    append(separator, w);
    separator = " ";
  }
  append(" >", out.string());
  append(" 2>", err.string());
  return cmd;
}

//! Runs `words` (a program and its arguments) from the source folder (so ../shared/data paths
//! work), its output in a folder of its own (tests run in parallel processes).
inline CliRun run_command(const std::vector<std::string>& words) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("mercator-cli-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
  std::filesystem::create_directories(dir);
  const std::string cmd = shell_line(source_dir(), words, dir / "out", dir / "err");
  const int status = std::system(cmd.c_str());
  CliRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = slurp(dir / "out");
  run.err = slurp(dir / "err");
  std::filesystem::remove_all(dir);
  return run;
}

//! Runs `mercator args...` from the source folder.
inline CliRun run_cli(const std::vector<std::string>& args) {
  std::vector<std::string> words{cli_path().string()};
  words.insert(words.end(), args.begin(), args.end());
  return run_command(words);
}

}  // namespace mercator::testing
