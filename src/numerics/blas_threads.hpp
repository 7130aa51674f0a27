//! \file blas_threads.hpp
//! BLAS threading around our own parallel loops (not public).
#pragma once

#include <dlfcn.h>

#include <mutex>

namespace mercator::numerics_detail {

//! OpenBLAS's thread count set to one while parts of a factorization run on several threads
//! (their BLAS calls are small; two threads of each would oversubscribe two cores), restored when
//! the last of any concurrent split factorizations or solves ends. No-op for other BLAS libraries.
class SingleThreadedBlas {
 public:
  SingleThreadedBlas() {
    static const auto set =
        reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    static const auto get =
        reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    set_ = get ? set : nullptr;
    if (!set_) return;
    const std::lock_guard lock(mutex_);
    if (users_++ == 0) {
      saved_ = get();
      set_(1);
    }
  }
  ~SingleThreadedBlas() {
    if (!set_) return;
    const std::lock_guard lock(mutex_);
    if (--users_ == 0) set_(saved_);
  }
  SingleThreadedBlas(const SingleThreadedBlas&) = delete;
  SingleThreadedBlas& operator=(const SingleThreadedBlas&) = delete;

 private:
  void (*set_)(int) = nullptr;
  static inline std::mutex mutex_;
  static inline int users_ = 0;  //!< guards alive
  static inline int saved_ = 1;  //!< the thread count before the first guard
};

}  // namespace mercator::numerics_detail
