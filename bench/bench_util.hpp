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

//! Runs work() in a child process; work returns {seconds, value}.
inline Sample run_in_child(const std::function<std::pair<double, double>()>& work) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    close(fds[0]);
    double out[2] = {-1.0, 0.0};
    try {
      const auto [s, v] = work();
      out[0] = s;
      out[1] = v;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench child failed: %s\n", e.what());
    }
    if (write(fds[1], out, sizeof out) != static_cast<ssize_t>(sizeof out)) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  double in[2] = {-1.0, 0.0};
  const ssize_t got = read(fds[0], in, sizeof in);
  close(fds[0]);
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  if (got != static_cast<ssize_t>(sizeof in) || in[0] < 0.0)
    throw std::runtime_error("benchmark child failed");
  return {in[0], static_cast<double>(usage.ru_maxrss) / 1024.0, in[1]};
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
