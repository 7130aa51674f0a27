#include "cli_common.hpp"

#include <mercator/core/atomic_file.hpp>
#include <mercator/error.hpp>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <limits>
#include <new>
#include <sstream>

namespace mercator::cli {

namespace {

//! What the readers advise for a file of points without faces (names the library function).
constexpr const char* kPointCloudAdvice =
    "use read_point_cloud (`mercator triangulate`) to mesh it";

//! `mercator triangulate` meshes point clouds once it exists (apps/mercator/triangulate_command).
constexpr bool kTriangulateAvailable = true;

std::string point_cloud_advice() {
  return kTriangulateAvailable ? "mesh it with `mercator triangulate` first"
                               : "mercator cannot mesh point clouds yet; give a mesh with faces";
}

}  // namespace

ReadMeshResult load_mesh(const std::filesystem::path& path,
                         const std::function<void(const ReadMeshResult&)>& check) {
  try {
    ReadMeshResult result = read_mesh(path);
    if (check) check(result);
    for (const std::string& w : result.warnings) warn(w);
    return result;
  } catch (const Error& e) {
    throw ExitError{kBadInput, for_cli_user(e.what(), {{kPointCloudAdvice, point_cloud_advice()}})};
  }
}

void require_manifold(const std::string& name, const ReadMeshResult& read, const std::string& fix) {
  const ValidationReport& v = read.validation;
  if (v.non_manifold_edges.count > 0 || v.non_manifold_vertices.count > 0)
    throw ExitError{kBadInput, name + ": the mesh is not manifold (" +
                                   std::to_string(v.non_manifold_edges.count) +
                                   " edges with three or more faces, " +
                                   std::to_string(v.non_manifold_vertices.count) +
                                   " bowtie vertices); " + fix};
}

void require_connected_manifold(const std::string& name, const ReadMeshResult& read,
                                const std::string& method) {
  require_manifold(name, read,
                   method +
                       " needs a manifold surface: repair the mesh first (split or delete the "
                       "non-manifold parts)");
  const ValidationReport& v = read.validation;
  const int components = connected_components(read.mesh);
  if (components > 1)
    throw ExitError{
        kBadInput,
        name + ": the mesh has " + std::to_string(components) + " connected components" +
            (v.isolated_vertices.count > 0
                 ? " (" + std::to_string(v.isolated_vertices.count) + " of them isolated vertices)"
                 : std::string()) +
            "; " + method +
            " maps one connected surface: split the mesh into its "
            "components and run it on each"};
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::numeric_limits<double>::infinity();  // unknown
  return static_cast<double>(pages) * static_cast<double>(page);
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

namespace {

//! The path with every existing part resolved (weakly_canonical of the absolute path).
std::filesystem::path canonical_of(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path c = std::filesystem::weakly_canonical(std::filesystem::absolute(path), ec);
  return ec ? std::filesystem::absolute(path).lexically_normal() : c;
}

//! The folder an output goes into ("." for a bare file name).
std::filesystem::path folder_of(const std::filesystem::path& path) {
  const std::filesystem::path parent = path.parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

void check_writable_folder(const std::filesystem::path& folder, const std::string& option,
                           const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw ExitError{kIOFailure, option + " " + path.string() + ": the folder " + folder.string() +
                                    " does not exist; create it first"};
  if (::access(folder.c_str(), W_OK) != 0)
    throw ExitError{kIOFailure, option + " " + path.string() + ": the folder " + folder.string() +
                                    " is not writable; choose another folder"};
}

}  // namespace

void OutputSet::claim(const std::filesystem::path& path, const std::string& option, bool input) {
  const std::filesystem::path c = canonical_of(path);
  for (const Entry& e : entries_) {
    if (e.canonical != c) continue;
    if (input && e.input) return;  // the same file read twice is fine
    if (e.input || input)
      throw ExitError{kBadInput, (input ? e.option : option) + " " + path.string() +
                                     " is the input " + (input ? option : e.option) +
                                     "; write the output to another file"};
    throw ExitError{kBadInput, option + " " + path.string() + " is also the output of " + e.option +
                                   "; give each output its own file"};
  }
  entries_.push_back({c, option, input});
  if (!input) outputs_.push_back(path);
}

void OutputSet::add_input(const std::filesystem::path& path, const std::string& option) {
  claim(path, option, true);
}

void OutputSet::add(const std::filesystem::path& path, const std::string& option,
                    const std::vector<std::string>& allowed, const std::string& what) {
  if (path.empty()) return;
  check_output_extension(path, allowed, what);
  add_companion(path, option);
}

void OutputSet::add_companion(const std::filesystem::path& path, const std::string& option) {
  if (path.empty()) return;
  claim(path, option, false);
  check_writable_folder(folder_of(path), option, path);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ExitError{kIOFailure, option + " " + path.string() + " is a folder; name a file"};
}

void OutputSet::add_folder(const std::filesystem::path& folder, const std::string& option) {
  if (folder.empty()) return;
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw ExitError{kIOFailure, option + " " + folder.string() +
                                    ": not a folder; create it first or name an existing one"};
}

void OutputSet::commit(const std::function<void()>& write) const {
  namespace fs = std::filesystem;
  struct Kept {
    fs::path output, backup;  // backup: a hard link (or copy) of the file that exists now
    bool existed = false;
  };
  std::vector<Kept> kept;
  for (std::size_t i = 0; i < outputs_.size(); ++i) {
    Kept k{outputs_[i], {}, false};
    std::error_code ec;
    k.existed = fs::exists(k.output, ec);
    if (k.existed && fs::is_regular_file(k.output, ec)) {
      k.backup = folder_of(k.output) / ("." + k.output.filename().string() + ".keep-" +
                                        std::to_string(::getpid()) + "-" + std::to_string(i));
      fs::create_hard_link(k.output, k.backup, ec);
      if (ec) fs::copy_file(k.output, k.backup, fs::copy_options::overwrite_existing, ec);
      if (ec) k.backup.clear();
    }
    kept.push_back(std::move(k));
  }
  auto drop_backups = [&kept] {
    std::error_code ec;
    for (const Kept& k : kept)
      if (!k.backup.empty()) fs::remove(k.backup, ec);
  };
  try {
    writing(write);
  } catch (...) {
    std::error_code ec;
    for (const Kept& k : kept) {
      if (!k.existed)
        fs::remove(k.output, ec);  // new in this run
      else if (!k.backup.empty())
        fs::rename(k.backup, k.output, ec);  // put the old file back
    }
    drop_backups();
    throw;
  }
  drop_backups();
}

std::string for_cli_user(std::string message,
                         const std::vector<std::pair<std::string, std::string>>& replacements) {
  const std::size_t colon = message.find(": ");
  if (colon != std::string::npos && colon > 0 && message.find('_') < colon &&
      std::all_of(message.begin(), message.begin() + static_cast<std::ptrdiff_t>(colon),
                  [](char c) { return std::islower(static_cast<unsigned char>(c)) || c == '_'; }))
    message.erase(0, colon + 2);
  for (const auto& [from, to] : replacements) {
    for (std::size_t at = message.find(from); at != std::string::npos;
         at = message.find(from, at + to.size()))
      message.replace(at, from.size(), to);
  }
  return message;
}

std::vector<int> parse_vertex_ids(const std::string& text, const std::string& option,
                                  std::size_t count) {
  std::string example;
  for (std::size_t i = 0; i < count; ++i) example += (i ? "," : "") + std::to_string(10 * i);
  const std::string usage = "give " + std::to_string(count) + " comma-separated vertex ids, e.g. " +
                            option + " " + example;
  std::vector<int> ids;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    try {
      std::size_t used = 0;
      ids.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw ExitError{kBadInput, option + ": '" + item + "' is not a vertex id; " + usage};
    }
  }
  if (ids.size() != count)
    throw ExitError{kBadInput, option + " got " + std::to_string(ids.size()) + " ids; " + usage};
  return ids;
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
