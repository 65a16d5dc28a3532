// main() of every benchmark binary: Google Benchmark's, except that the exit status is 1 when a
// benchmark reported an error (SkipWithError: ibvs and ViSP disagreeing, a step that did not
// return ok, ...), so a smoke run in scripts/test fails instead of printing the error and
// passing. The display reporter is the one --benchmark_format asks for; only its verdict is
// watched.
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

namespace {

class ErrorWatchingReporter : public benchmark::BenchmarkReporter {
 public:
  explicit ErrorWatchingReporter(benchmark::BenchmarkReporter* inner) : inner_(inner) {}

  bool ReportContext(const Context& context) override {
    inner_->SetOutputStream(&GetOutputStream());
    inner_->SetErrorStream(&GetErrorStream());
    return inner_->ReportContext(context);
  }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) failed_ = failed_ || r.error_occurred;
    inner_->ReportRuns(runs);
  }
  void Finalize() override { inner_->Finalize(); }

  bool failed() const { return failed_; }

 private:
  std::unique_ptr<benchmark::BenchmarkReporter> inner_;
  bool failed_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ErrorWatchingReporter reporter(benchmark::CreateDefaultDisplayReporter());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return reporter.failed() ? 1 : 0;
}
