// Shared helpers of the subcommands: exit codes, loading input, warnings, JSON reports.
// Only apps/ parses arguments or prints (DESIGN.md).
#pragma once

#include <mercator/core/polygon_soup.hpp>
#include <mercator/core/topology.hpp>
#include <mercator/error.hpp>
#include <mercator/io/mesh_io.hpp>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace mercator::cli {

//! Exit codes of the CLI contract (DESIGN.md).
enum ExitCode : int { kSuccess = 0, kAlgorithmFailed = 1, kBadInput = 2, kIOFailure = 3 };

//! Thrown by subcommands to end with a given exit code and a one-line message.
struct ExitError {
  int code;
  std::string message;
};

//! A subcommand: its CLI11 app and what to run when it was chosen.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

//! Reads a mesh; any failure becomes ExitError{kBadInput} (a missing or bad input file is bad
//! input, not an I/O failure of ours). Repair warnings are printed to stderr, after `check`
//! (if given) accepted the mesh, so that a rejected input gets its one error line only.
ReadMeshResult load_mesh(const std::filesystem::path& path,
                         const std::function<void(const ReadMeshResult&)>& check = {});

//! The extension of p in lower case (".obj").
std::string lower_extension(const std::filesystem::path& p);

//! Runs a write; the library's I/O errors become ExitError{kIOFailure} (our output could not be
//! written).
template <class F>
void writing(F&& write) {
  try {
    write();
  } catch (const IOError& e) {
    throw ExitError{kIOFailure, e.what()};
  }
}

//! Checks that an output path can be written by extension before any work is done.
void check_output_extension(const std::filesystem::path& path,
                            const std::vector<std::string>& allowed, const std::string& what);

//! "mercator: warning: ..." on stderr.
void warn(const std::string& message);

//! The `input` object of every report (and of `mercator info --json`).
nlohmann::json input_json(const SurfaceMesh& mesh, const TopologySummary& topology);

//! Writes JSON atomically (pretty, 2 spaces); IOError -> ExitError{kIOFailure}.
void write_json(const std::filesystem::path& path, const nlohmann::json& json);

//! Runs `body`, mapping library exceptions to exit codes and one-line messages on stderr.
int run_guarded(const std::function<int()>& body);

//! True when stderr is a terminal (progress bars are drawn only then).
bool stderr_is_terminal();

//! A progress bar on stderr, drawn only on a terminal; cheap to update often.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  //! fraction in [0, 1]; `detail` is printed after the bar.
  void update(double fraction, const std::string& detail = {});
  void finish();

 private:
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  int last_permille_ = -1;
};

}  // namespace mercator::cli
