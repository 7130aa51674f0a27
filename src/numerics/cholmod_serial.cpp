// The OpenMP entry points of mercator's private copy of CHOLMOD's supernodal factorization
// (cmake/SerialCholmod.cmake renames its calls to these): each `#pragma omp parallel` region runs
// on the calling thread as a team of one. The process's own OpenMP runtime (GOMP_parallel,
// omp_get_num_threads ...) stays as it is for every other caller.
extern "C" {

void mercator_serial_omp_parallel(void (*region)(void*), void* data, unsigned /*num_threads*/,
                                  unsigned /*flags*/) {
  region(data);
}

// A team of one, also when the caller itself runs inside a parallel region of its own: the
// outlined loops split their range by these, and must take all of it.
int mercator_serial_omp_get_num_threads() {
  return 1;
}

int mercator_serial_omp_get_thread_num() {
  return 0;
}

}  // extern "C"
