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

//! Refuses (ExitError{kBadInput}) a mesh with non-manifold edges or vertices, naming them, then
//! `fix` (what to do).
void require_manifold(const std::string& name, const ReadMeshResult& read, const std::string& fix);

//! Refuses (ExitError{kBadInput}) a mesh with non-manifold edges or vertices, or of more than one
//! connected component; `method` names who needs one connected manifold surface ("the atlas").
void require_connected_manifold(const std::string& name, const ReadMeshResult& read,
                                const std::string& method);

//! The machine's physical memory in bytes (sysconf; infinity where it cannot be read).
double physical_memory_bytes();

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

//! Every file a run reads and writes, so that a run keeps the CLI contract on its outputs:
//! no output replaces an input or another output of the same run, every output's folder exists
//! before work starts, and a run that fails while writing leaves no new file and every old one
//! as it was. Paths are compared canonically (`./a.obj` and `a.obj` are one file; symbolic links
//! are followed).
//!
//!   OutputSet files;
//!   files.add_input(mesh_path, "MESH");
//!   files.add(out, "-o", {".obj", ".ply"}, "output mesh");   // before reading the input
//!   files.add(report, "--report", {".json"}, "report");
//!   files.add_companion(mtl, "-o (its material file)");       // files an output implies
//!   ... compute ...
//!   files.commit([&] { write_mesh(...); write_json(...); });  // all or nothing
class OutputSet {
 public:
  //! An input of the run; `option` names it in messages ("MESH", "--base").
  void add_input(const std::filesystem::path& path, const std::string& option);
  //! An output named by `option`. Checks the extension (ExitError{kBadInput}, like
  //! check_output_extension), that it is neither an input nor another output
  //! (ExitError{kBadInput}), and that its folder exists and is writable and the path is not a
  //! folder (ExitError{kIOFailure}). An empty path is ignored (an option not given).
  void add(const std::filesystem::path& path, const std::string& option,
           const std::vector<std::string>& allowed, const std::string& what);
  //! A file written beside an output (OUT.mtl, OUT-checker.png, FILE.png of a CSV): the same
  //! checks without the extension.
  void add_companion(const std::filesystem::path& path, const std::string& option);
  //! Folders a run writes into (metrics --histograms): must exist (ExitError{kIOFailure}).
  void add_folder(const std::filesystem::path& folder, const std::string& option);
  //! Runs `write` (the run's writes, each atomic). If it throws, the outputs it created are
  //! removed and the ones it replaced are restored (from hard links taken before), then the
  //! exception propagates (an IOError as ExitError{kIOFailure}).
  void commit(const std::function<void()>& write) const;

  [[nodiscard]] const std::vector<std::filesystem::path>& outputs() const { return outputs_; }

 private:
  struct Entry {
    std::filesystem::path canonical;
    std::string option;
    bool input;
  };
  void claim(const std::filesystem::path& path, const std::string& option, bool input);
  std::vector<Entry> entries_;
  std::vector<std::filesystem::path> outputs_;
};

//! A library message for a CLI user: a leading "function_name: " (a snake_case identifier) is
//! dropped and each (library name, option) pair is replaced, e.g. {"target_faces",
//! "--base-faces"}, so that the message names the option to change.
[[nodiscard]] std::string for_cli_user(
    std::string message, const std::vector<std::pair<std::string, std::string>>& replacements = {});

//! Parses `count` comma-separated vertex ids given to `option` ("--corners 0,10,20,30");
//! anything else is ExitError{kBadInput} naming the option and an example.
std::vector<int> parse_vertex_ids(const std::string& text, const std::string& option,
                                  std::size_t count);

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
