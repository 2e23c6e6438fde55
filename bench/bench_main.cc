// Runs every benchmark with repetitions and prints one line per figure:
//   BENCH <name> <median> <unit>
// Google Benchmark's own table goes to stderr-like console output above; the BENCH lines are the
// figures reported in notes and issues (never asserted in tests).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "bench/bench_figures.h"

namespace {

class MedianCollector : public benchmark::ConsoleReporter {
 public:
  MedianCollector() : ConsoleReporter(OO_Tabular) {}  // no colour codes in logs
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      Median m;
      m.real_time_ns = run.GetAdjustedRealTime() * Multiplier(run.time_unit);
      for (const auto& [key, counter] : run.counters) m.counters[key] = counter.value;
      // Keyed by the function name and, for benchmarks with arguments, "/" and the arguments.
      const std::string& args = run.run_name.args;
      medians_[run.run_name.function_name + (args.empty() ? "" : "/" + args)] = m;
    }
  }
  const std::map<std::string, saki::bench::Median>& medians() const { return medians_; }

 private:
  using Median = saki::bench::Median;
  static double Multiplier(benchmark::TimeUnit unit) {
    switch (unit) {
      case benchmark::kNanosecond:
        return 1.0;
      case benchmark::kMicrosecond:
        return 1e3;
      case benchmark::kMillisecond:
        return 1e6;
      case benchmark::kSecond:
        return 1e9;
    }
    return 1.0;
  }
  std::map<std::string, Median> medians_;
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  std::string reps = "--benchmark_repetitions=5";
  std::string aggregates = "--benchmark_report_aggregates_only=true";
  args.push_back(reps.data());
  args.push_back(aggregates.data());
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stdout);
  for (const auto& line : saki::bench::Figures(reporter.medians())) {
    std::printf("BENCH %s %.6g %s\n", line.name.c_str(), line.value, line.unit.c_str());
  }
  return 0;
}
