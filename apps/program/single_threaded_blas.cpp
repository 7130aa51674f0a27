// Linked into mercator's own programs only (the CLI, the tests, the benchmarks), never into the
// library: these processes are ours, so they may set process-wide state that the library must
// leave alone. mercator's parallel loops run on TBB threads and call BLAS from inside them (the
// split factorizations, the charts' MIPS solves), where threaded OpenBLAS would only
// oversubscribe the cores; one BLAS thread per caller is the better setting for the whole run.
// A program that links the library chooses its own BLAS threading (README, "How the code is laid
// out").
#include <dlfcn.h>

namespace {

//! openblas_set_num_threads(1) when the process's BLAS is OpenBLAS; nothing otherwise.
[[maybe_unused]] const bool kSingleThreadedBlas = [] {
  const auto set = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (set) set(1);
  return set != nullptr;
}();

}  // namespace
