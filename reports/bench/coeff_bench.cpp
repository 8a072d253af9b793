// coeff_bench.cpp — cost of compensating one reading and of parsing one blob: the C99 firmware
// reference against the station's C++ model (the baseline), measured in the same run.
// Prints each figure and the ratio C reference / C++ baseline.
#include "ats/reports/coeff_blob.hpp"
#include "ats_coeff.h"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

namespace {

using namespace ats::reports;

CoefficientSet bench_set() {
  CoefficientSet s;
  s.device_serial = "QA-2026-00417";
  s.model = "QPA-14";
  s.cal_min_c = -40.0;
  s.cal_max_c = 70.0;
  s.bias_g = {1.2e-3, 18e-6, -4.0e-8, 2.0e-10};
  s.k1_ref = 1.3125;
  s.scale = {150e-6, -3.0e-7, 1.5e-9};
  return s;
}

// Temperatures sweep −50..+80 °C so a share of the calls take the clipping branch.
double temp_at(std::size_t i) { return -50.0 + 0.37 * static_cast<double>(i % 352); }

void BM_CppCompensate(benchmark::State& state) {
  const CoefficientSet s = bench_set();
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = compensate(s, 1.3, temp_at(i++));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_CppCompensate);

void BM_CReferenceCompensate(benchmark::State& state) {
  const auto blob = encode_blob(bench_set()).value();
  ats_coeff_set c;
  if (ats_coeff_parse(blob.data(), blob.size(), nullptr, &c) != ATS_COEFF_OK) state.SkipWithError("parse");
  std::size_t i = 0;
  ats_comp_result r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ats_coeff_compensate(&c, 1.3, temp_at(i++), &r));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_CReferenceCompensate);

void BM_CppDecodeBlob(benchmark::State& state) {
  const auto blob = encode_blob(bench_set()).value();
  for (auto _ : state) {
    auto r = decode_blob(blob);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_CppDecodeBlob);

void BM_CReferenceParseBlob(benchmark::State& state) {
  const auto blob = encode_blob(bench_set()).value();
  ats_coeff_set c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ats_coeff_parse(blob.data(), blob.size(), "QA-2026-00417", &c));
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_CReferenceParseBlob);

// Console output plus a record of each benchmark's CPU time per iteration, for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  std::map<std::string, double> ns_per_iter;
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) ns_per_iter[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto ratio = [&](const char* what, const std::string& c, const std::string& cpp) {
    if (reporter.ns_per_iter.count(c) && reporter.ns_per_iter.count(cpp) && reporter.ns_per_iter[cpp] > 0) {
      std::printf("%s: C reference %.1f ns, C++ baseline %.1f ns, ratio C/C++ = %.2f\n", what,
                  reporter.ns_per_iter[c], reporter.ns_per_iter[cpp],
                  reporter.ns_per_iter[c] / reporter.ns_per_iter[cpp]);
    }
  };
  ratio("compensate one reading", "BM_CReferenceCompensate", "BM_CppCompensate");
  ratio("parse one blob (244 B)", "BM_CReferenceParseBlob", "BM_CppDecodeBlob");
  benchmark::Shutdown();
  return 0;
}
