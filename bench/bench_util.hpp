// Benchmark helpers: run a piece of work in a forked child so that each measurement has its own
// peak memory (wait4's ru_maxrss), take medians over repetitions, print Markdown rows.
#pragma once

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mercator::bench {

struct Sample {
  double seconds = 0.0;      //!< what the work measured itself (in-process, I/O as it decides)
  double peak_rss_mb = 0.0;  //!< peak resident memory of the child process
  double value = 0.0;        //!< a result to compare (energy, face count ...)
};

//! What a child measured: its values (work's own) and its peak resident memory.
struct ChildResult {
  std::vector<double> values;
  double peak_rss_mb = 0.0;
};

//! Runs work() in a child process; work returns `count` numbers (seconds, energies ...).
//! \throw std::runtime_error if the child fails or dies.
inline ChildResult run_values_in_child(std::size_t count,
                                       const std::function<std::vector<double>()>& work) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  const auto bytes = static_cast<ssize_t>((count + 1) * sizeof(double));
  if (pid == 0) {
    close(fds[0]);
    std::vector<double> out(count + 1, 0.0);  // out[0] = 1 on success
    try {
      const std::vector<double> v = work();
      std::copy_n(v.begin(), std::min(count, v.size()), out.begin() + 1);
      out[0] = v.size() == count ? 1.0 : 0.0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench child failed: %s\n", e.what());
    }
    if (write(fds[1], out.data(), static_cast<std::size_t>(bytes)) != bytes) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  std::vector<double> in(count + 1, 0.0);
  ssize_t got = 0;
  while (got < bytes) {
    const ssize_t n = read(fds[0], reinterpret_cast<char*>(in.data()) + got,
                           static_cast<std::size_t>(bytes - got));
    if (n <= 0) break;
    got += n;
  }
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (got != bytes || in[0] != 1.0) throw std::runtime_error("benchmark child failed");
  return {std::vector<double>(in.begin() + 1, in.end()),
          static_cast<double>(usage.ru_maxrss) / 1024.0};
}

//! Runs work() in a child process; work returns {seconds, value}.
inline Sample run_in_child(const std::function<std::pair<double, double>()>& work) {
  const ChildResult r = run_values_in_child(2, [&] {
    const auto [s, v] = work();
    if (s < 0.0) throw std::runtime_error("negative time");
    return std::vector<double>{s, v};
  });
  return {r.values[0], r.peak_rss_mb, r.values[1]};
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

//! Median seconds / peak memory / value over `repetitions` child runs.
inline Sample median_of(int repetitions, const std::function<std::pair<double, double>()>& work) {
  std::vector<double> s, m, v;
  for (int i = 0; i < repetitions; ++i) {
    const Sample x = run_in_child(work);
    s.push_back(x.seconds);
    m.push_back(x.peak_rss_mb);
    v.push_back(x.value);
  }
  return {median(s), median(m), median(v)};
}

inline double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

//! Machine line for the Markdown output: CPU model and core count.
inline std::string machine_description() {
  std::string model = "unknown CPU";
  if (FILE* f = std::fopen("/proc/cpuinfo", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, f)) {
      std::string l(line);
      if (l.rfind("model name", 0) == 0) {
        model = l.substr(l.find(':') + 2);
        if (!model.empty() && model.back() == '\n') model.pop_back();
        break;
      }
    }
    std::fclose(f);
  }
  return model + ", " + std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) + " cores";
}

}  // namespace mercator::bench
