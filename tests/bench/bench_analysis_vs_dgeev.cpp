// A large-model analysis against the one LAPACK call it cannot avoid.
//
// Model (tests/analysis/large_models.h, as bench_large_model): 480 lightly
// damped bending modes bordered by 40 dense rows and columns, 1000 states,
// 2 inputs, 3 outputs. Measured in this one run and printed with the ratios:
//   dgeev      LAPACK dgeev with left and right eigenvectors of A (the
//              reference: any eigen table needs at least this)
//   table      ComputeEigenTable (dgeev, the left eigenvectors scaled to
//              W V = I and checked, participation factors, sorting)
//   analyze    `lvlin analyze MODEL.mat --out D --hz 0.0016:1592:2000
//              --no-plots --loop 1:1`: eigen table, every Bode pair on 2000
//              frequencies and the all-crossing margins of loop u1 -> y1,
//              the whole command (reading the file, writing the report)
//   sweep      ComputeBodes of every pair on the 2000 frequencies on 1 and on
//              2 threads (the same bits; the ratio is the parallel speed-up)
// Targets (README, "Performance"): analyze <= 4x dgeev, table <= 1.5x dgeev,
// sweep on 2 threads >= 1.7x faster than on 1 (on an otherwise idle
// 2-core machine; on a shared one the ratios move with the load).
//
// Run: build/tests/bench_analysis_vs_dgeev [--repeat N]   (Release build)
// Each figure is the median of N runs (default 3), printed with its range,
// in wall-clock and in CPU seconds (this process and the lvlin child).

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/eigen_table.h"
#include "analysis/frequency_response.h"
#include "lib/mat_io.h"
#include "tests/analysis/large_models.h"
#include "tests/analysis/lti_builders.h"

extern "C" void dgeev_(const char* jobvl, const char* jobvr, const int* n, double* a, const int* lda,
                       double* wr, double* wi, double* vl, const int* ldvl, double* vr,
                       const int* ldvr, double* work, const int* lwork, int* info, std::size_t,
                       std::size_t);

namespace {

using Clock = std::chrono::steady_clock;

// CPU seconds of this process and its finished children (every thread).
double CpuSeconds() {
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  const auto s = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  return s(self.ru_utime) + s(self.ru_stime) + s(children.ru_utime) + s(children.ru_stime);
}

struct Timing {
  double median = 0, lo = 0, hi = 0;  ///< wall clock
  double cpu = 0;                     ///< median CPU seconds (all threads)
};

template <class F>
Timing Time(int repeat, F&& f) {
  std::vector<double> t, c;
  for (int r = 0; r < repeat; ++r) {
    const double c0 = CpuSeconds();
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - a).count());
    c.push_back(CpuSeconds() - c0);
  }
  std::sort(t.begin(), t.end());
  std::sort(c.begin(), c.end());
  return {t[t.size() / 2], t.front(), t.back(), c[c.size() / 2]};
}

void Dgeev(const Eigen::MatrixXd& a_in) {
  Eigen::MatrixXd a = a_in;
  const int n = static_cast<int>(a.rows());
  std::vector<double> wr(n), wi(n), vl(static_cast<size_t>(n) * n), vr(static_cast<size_t>(n) * n);
  int info = 0, lwork = -1;
  double query = 0;
  const char v = 'V';
  dgeev_(&v, &v, &n, a.data(), &n, wr.data(), wi.data(), vl.data(), &n, vr.data(), &n, &query, &lwork,
         &info, 1, 1);
  lwork = static_cast<int>(query);
  std::vector<double> work(static_cast<size_t>(lwork));
  dgeev_(&v, &v, &n, a.data(), &n, wr.data(), wi.data(), vl.data(), &n, vr.data(), &n, work.data(),
         &lwork, &info, 1, 1);
  if (info != 0) std::abort();
}

void Print(const char* what, const Timing& t, const Timing& ref) {
  std::printf("| %-44s | %7.2f s | %5.2f .. %5.2f s | %6.2fx | %7.2f s | %6.2fx |\n", what, t.median,
              t.lo, t.hi, t.median / ref.median, t.cpu, t.cpu / ref.cpu);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  if (argc > 2 && std::string(argv[1]) == "--repeat") repeat = std::max(1, std::atoi(argv[2]));
  lvlin::testing::BorderedModalSpec spec;
  spec.num_modes = 480;
  spec.num_border = 40;
  spec.f_min_hz = 0.2;
  spec.f_max_hz = 500.0;
  const lvlin::LinearModel m =
      lvlin::testing::Named(lvlin::testing::ToDense(lvlin::testing::MakeBorderedModal(spec).model));
  const auto dir = std::filesystem::temp_directory_path() / "lvlin_bench_analysis_vs_dgeev";
  std::filesystem::create_directories(dir);
  const auto model_file = dir / "large.mat";
  lvlin::WriteMat(m, model_file);
  const std::vector<double> f = lvlin::LogGridHz(0.0016, 1592.0, 2000);

  const Timing dgeev = Time(repeat, [&] { Dgeev(m.A); });
  const Timing table = Time(repeat, [&] { (void)lvlin::ComputeEigenTable(m); });
  const std::string command = std::string(LVLIN_EXE) + " analyze " + model_file.string() + " --out " +
                              (dir / "out").string() +
                              " --hz 0.0016:1592:2000 --no-plots --loop 1:1 > /dev/null";
  const Timing analyze = Time(repeat, [&] {
    if (std::system(command.c_str()) != 0) std::abort();
  });
  const Timing sweep1 = Time(repeat, [&] { (void)lvlin::ComputeBodes(m, {}, f, {.threads = 1}); });
  const Timing sweep2 = Time(repeat, [&] { (void)lvlin::ComputeBodes(m, {}, f, {.threads = 2}); });

  std::printf("\n%d states, %d inputs, %d outputs, 2000 frequencies; median of %d runs\n\n",
              m.num_states(), m.num_inputs(), m.num_outputs(), repeat);
  std::printf("| %-44s | wall      | range            | ratio   | CPU       | ratio   |\n", "step");
  std::printf("|---|---|---|---|---|---|\n");
  Print("LAPACK dgeev, left and right eigenvectors", dgeev, dgeev);
  Print("eigen table (ComputeEigenTable)", table, dgeev);
  Print("lvlin analyze, 6 Bode pairs, --loop 1:1", analyze, dgeev);
  Print("frequency sweep, 6 pairs, 1 thread", sweep1, dgeev);
  Print("frequency sweep, 6 pairs, 2 threads", sweep2, dgeev);
  std::printf("\nwall: analyze / dgeev %.2f (target <= 4), table / dgeev %.2f (target <= 1.5), "
              "sweep 1 thread / 2 threads %.2f (target >= 1.7)\n",
              analyze.median / dgeev.median, table.median / dgeev.median, sweep1.median / sweep2.median);
  std::printf("CPU:  analyze / dgeev %.2f, table / dgeev %.2f (a loaded machine stretches wall "
              "time unevenly; CPU time counts every thread, so it is no speed-up measure)\n",
              analyze.cpu / dgeev.cpu, table.cpu / dgeev.cpu);
  std::filesystem::remove_all(dir);
  return 0;
}
