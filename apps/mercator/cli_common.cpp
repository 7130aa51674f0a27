#include "cli_common.hpp"

#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <new>

namespace mercator::cli {

ReadMeshResult load_mesh(const std::filesystem::path& path,
                         const std::function<void(const ReadMeshResult&)>& check) {
  try {
    ReadMeshResult result = read_mesh(path);
    if (check) check(result);
    for (const std::string& w : result.warnings) warn(w);
    return result;
  } catch (const Error& e) {
    throw ExitError{kBadInput, e.what()};
  }
}

std::string lower_extension(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void check_output_extension(const std::filesystem::path& path,
                            const std::vector<std::string>& allowed, const std::string& what) {
  const std::string ext = lower_extension(path);
  for (const std::string& a : allowed)
    if (ext == a) return;
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
  throw ExitError{
      kBadInput, path.string() + ": unknown " + what + " format '" + ext + "'; use one of " + list};
}

void warn(const std::string& message) {
  std::cerr << "mercator: warning: " << message << '\n';
}

nlohmann::json input_json(const SurfaceMesh& mesh, const TopologySummary& t) {
  return {{"vertices", t.vertices},
          {"edges", t.edges},
          {"faces", t.faces},
          {"components", t.components},
          {"boundary_loops", t.boundary_loop_lengths.size()},
          {"boundary_loop_lengths", t.boundary_loop_lengths},
          {"euler_characteristic", t.euler_characteristic},
          {"genus", t.genus},
          {"is_disc", t.is_disc}};
}

void write_json(const std::filesystem::path& path, const nlohmann::json& json) {
  try {
    write_file_atomically(path, [&](std::ostream& out) { out << json.dump(2) << '\n'; });
  } catch (const Error& e) {
    throw ExitError{kIOFailure, e.what()};
  }
}

int run_guarded(const std::function<int()>& body) {
  auto fail = [](int code, const std::string& message) {
    std::cerr << "mercator: error: " << message << '\n';
    return code;
  };
  try {
    return body();
  } catch (const ExitError& e) {
    return fail(e.code, e.message);
  } catch (const InputError& e) {
    return fail(kBadInput, e.what());
  } catch (const TopologyError& e) {
    return fail(kBadInput, e.what());
  } catch (const IOError& e) {
    return fail(kIOFailure, e.what());
  } catch (const SolverError& e) {
    return fail(kAlgorithmFailed, e.what());
  } catch (const std::bad_alloc&) {
    return fail(kAlgorithmFailed, "out of memory");
  } catch (const std::exception& e) {
    return fail(kAlgorithmFailed, std::string("internal error: ") + e.what() +
                                      " (please report it with the input file)");
  }
}

bool stderr_is_terminal() {
  return isatty(fileno(stderr)) != 0;
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(stderr_is_terminal()) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(double fraction, const std::string& detail) {
  if (!enabled_ || finished_) return;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int permille = static_cast<int>(fraction * 1000.0);
  if (permille == last_permille_ && detail.empty()) return;
  last_permille_ = permille;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %5.1f%% %s\033[K", label_.c_str(), bar.c_str(), fraction * 100.0,
               detail.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  if (last_permille_ >= 0) std::fprintf(stderr, "\r\033[K");
}

}  // namespace mercator::cli
