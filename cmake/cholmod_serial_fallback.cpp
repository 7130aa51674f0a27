// Without libcholmod.a (cmake/SerialCholmod.cmake): mercator's entry forwards to the shared
// library's factorization, with CHOLMOD's own OpenMP regions.
#include <cholmod.h>

extern "C" int mercator_serial_cholmod_factorize_p(cholmod_sparse* a, double beta[2], int* fset,
                                                   size_t fsize, cholmod_factor* l,
                                                   cholmod_common* common) {
  return cholmod_factorize_p(a, beta, fset, fsize, l, common);
}
