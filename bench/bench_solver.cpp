// Solver benchmarks on simulated mngu0 sessions: warm-started solves per second per core, a full 12-sensor frame, the cold
// start, a general-purpose reference (Eigen's unsupported LevenbergMarquardt, analytic and
// numeric Jacobian) side by side with the ratio, and `emalive solve` on one hour of data.
//   build-*/bench/bench_solver [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>
#include <vector>

#include "protocol/formats/amp_stream.hpp"
#include "server/core/model/orientation.hpp"
#include "server/core/sim/session_simulator.hpp"
#include "server/core/solve/frame_solver.hpp"
#include "tests/core/solver_test_support.hpp"

namespace {

using namespace emalive::core;

// A simulated mngu0 session (the project's simulator: speech movement, head drift, one digit of
// noise), n frames of 12 channels, channel-major amplitudes per frame, and the truth.
struct Session {
  std::vector<float> amp;          // n x 72
  std::vector<SensorPose> truth;   // n x 12
  int frames = 0;
};
Session simulateSession(int frames, std::uint64_t seed) {
  SimOptions o;
  o.seed = seed;
  SessionSimulator sim(mngu0Layout(), o);
  Session s;
  s.frames = frames;
  s.amp.resize(static_cast<std::size_t>(frames) * 72);
  s.truth.resize(static_cast<std::size_t>(frames) * 12);
  for (int i = 0; i < frames; ++i) {
    const SimSample& x = sim.next();
    for (int k = 0; k < 72; ++k) s.amp[static_cast<std::size_t>(i) * 72 + k] = static_cast<float>(x.amp[k]);
    for (int c = 0; c < 12; ++c) {
      s.truth[static_cast<std::size_t>(i) * 12 + c].p_mm = x.poses[c].pos_mm;
      s.truth[static_cast<std::size_t>(i) * 12 + c].axis = x.poses[c].axis;
    }
  }
  return s;
}

// 100 s of the tongue-tip channel (T1) of a 200 Hz session.
const std::vector<test::TrackSample>& track() {
  static const std::vector<test::TrackSample> t = [] {
    const Session s = simulateSession(20000, 42);
    std::vector<test::TrackSample> v(s.frames);
    for (int i = 0; i < s.frames; ++i) {
      v[i].truth = s.truth[static_cast<std::size_t>(i) * 12];
      for (int k = 0; k < 6; ++k) v[i].amplitudes[k] = s.amp[static_cast<std::size_t>(i) * 72 + k];
    }
    return v;
  }();
  return t;
}

double g_emalive_ns_per_solve = 0;  // our local solve on the same warm starts (for the ratio)

void BM_WarmTrackedSolve(benchmark::State& state) {
  const SolverOptions options;
  const Ag500Model model;
  GlobalSearch search(model, options);
  ChannelTracker tracker(search, model, options);
  const auto& t = track();
  std::size_t i = 0;
  long iterations = 0, solves = 0, not_converged = 0;
  tracker.solve(t[0].amplitudes);
  for (auto _ : state) {
    if (++i == t.size()) {
      i = 1;
      state.PauseTiming();
      tracker.reset();
      tracker.solve(t[0].amplitudes);
      state.ResumeTiming();
    }
    const SolveSummary r = tracker.solve(t[i].amplitudes);
    benchmark::DoNotOptimize(r);
    iterations += r.iterations;
    not_converged += r.status != SolveStatus::Converged;
    ++solves;
  }
  state.SetItemsProcessed(solves);
  state.counters["iter_per_solve"] = static_cast<double>(iterations) / solves;
  state.counters["not_converged"] = static_cast<double>(not_converged);
}
BENCHMARK(BM_WarmTrackedSolve);

// The local LM alone from the previous sample's true pose (no tracker logic).
void BM_LocalSolveFromPrevious(benchmark::State& state) {
  const SolverOptions options;
  const Ag500Model model;
  LocalSolver local(model, options);
  const auto& t = track();
  std::size_t i = 0;
  long iterations = 0, solves = 0;
  for (auto _ : state) {
    if (++i == t.size()) i = 1;
    const LocalSolution s = local.solve(t[i].amplitudes, Vec6::Ones(), t[i - 1].truth);
    benchmark::DoNotOptimize(s);
    iterations += s.iterations;
    ++solves;
  }
  state.SetItemsProcessed(solves);
  state.counters["iter_per_solve"] = static_cast<double>(iterations) / solves;
}
BENCHMARK(BM_LocalSolveFromPrevious);

// The same warm starts with Eigen's general-purpose LM on (x, y, z, phi, theta).
struct AmpFunctor {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  const Ag500Model* model;
  Vec6 measured;
  int inputs() const { return 5; }
  int values() const { return 6; }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    f = model->amplitudes(x.head<3>(), axisFromAngles_rad(x[3], x[4])) - measured;
    return 0;
  }
  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& J) const {
    J = model->jacobianSpherical(x.head<3>(), x[3], x[4]);
    return 0;
  }
};

Eigen::VectorXd sphericalStart(const SensorPose& p) {
  const auto a = anglesFromAxis_deg(p.axis);
  Eigen::VectorXd x(5);
  x << p.p_mm, a.phi_deg * M_PI / 180, a.theta_deg * M_PI / 180;
  return x;
}

// Measures our local solver on the same data once (for the ratio).
double emaliveNsPerSolve() {
  if (g_emalive_ns_per_solve > 0) return g_emalive_ns_per_solve;
  const SolverOptions options;
  const Ag500Model model;
  LocalSolver local(model, options);
  const auto& t = track();
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0;
  for (int rep = 0; rep < 5; ++rep)
    for (std::size_t i = 1; i < t.size(); ++i) sink += local.solve(t[i].amplitudes, Vec6::Ones(), t[i - 1].truth).cost;
  benchmark::DoNotOptimize(sink);
  g_emalive_ns_per_solve =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / (5.0 * (t.size() - 1));
  return g_emalive_ns_per_solve;
}

template <bool kNumeric>
void BM_EigenReferenceLM(benchmark::State& state) {
  const Ag500Model model;
  const auto& t = track();
  const double ours_ns = emaliveNsPerSolve();
  std::size_t i = 0;
  long solves = 0, evaluations = 0;
  double err2 = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    if (++i == t.size()) i = 1;
    AmpFunctor f{&model, t[i].amplitudes};
    Eigen::VectorXd x = sphericalStart(t[i - 1].truth);
    if constexpr (kNumeric) {
      Eigen::NumericalDiff<AmpFunctor> nd(f);
      Eigen::LevenbergMarquardt<Eigen::NumericalDiff<AmpFunctor>> lm(nd);
      lm.parameters.xtol = 1e-10;
      lm.minimize(x);
      evaluations += lm.nfev;
    } else {
      Eigen::LevenbergMarquardt<AmpFunctor> lm(f);
      lm.parameters.xtol = 1e-10;
      lm.minimize(x);
      evaluations += lm.nfev + lm.njev;
    }
    err2 += (x.head<3>() - t[i].truth.p_mm).squaredNorm();
    ++solves;
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / solves;
  state.SetItemsProcessed(solves);
  state.counters["evals_per_solve"] = static_cast<double>(evaluations) / solves;
  state.counters["ratio_vs_emalive"] = ns / ours_ns;
  state.counters["emalive_ns"] = ours_ns;
  state.counters["rms_err_mm"] = std::sqrt(err2 / solves);
}
BENCHMARK_TEMPLATE(BM_EigenReferenceLM, false)->Name("BM_EigenReferenceLM/analytic");
BENCHMARK_TEMPLATE(BM_EigenReferenceLM, true)->Name("BM_EigenReferenceLM/numeric");

// A full 12-sensor AG500 frame, warm.
void BM_Frame12Sensors(benchmark::State& state) {
  const SolverOptions options;
  FrameSolver solver(options, T6Polarity::New, kAg500Channels);
  const int n = 4000;
  const std::vector<float> frames = simulateSession(n, 7).amp;
  std::vector<SolveSummary> out(kAg500Channels);
  solver.solveFrame(frames.data(), out.data());
  int s = 0;
  long count = 0;
  for (auto _ : state) {
    if (++s == n) {
      s = 1;
      state.PauseTiming();
      for (int c = 0; c < kAg500Channels; ++c) solver.tracker(c).reset();
      solver.solveFrame(frames.data(), out.data());
      state.ResumeTiming();
    }
    solver.solveFrame(&frames[static_cast<std::size_t>(s) * 72], out.data());
    benchmark::DoNotOptimize(out.data());
    ++count;
  }
  state.SetItemsProcessed(count * kAg500Channels);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(count), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Frame12Sensors);

// 20 s of garbage (uniform random amplitudes in +-3, all 12 channels, 4000 frames): what an
// unplugged or noisy channel costs. Arg 1: the default search backoff; 0: backoff off (every
// sample searches, as before issue 14). cpu_s_per_20s is the figure the issue asks for (< 2 s).
void BM_GarbageAmplitudes(benchmark::State& state) {
  SolverOptions options;
  if (state.range(0) == 0) options.search_backoff_after = 0;
  const int n = 4000;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<float> frames(static_cast<std::size_t>(n) * 72);
  for (float& v : frames) v = u(rng);
  std::vector<SolveSummary> out(kAg500Channels);
  long searches = 0;
  for (auto _ : state) {
    FrameSolver solver(options, T6Polarity::New, kAg500Channels);
    searches = 0;
    for (int f = 0; f < n; ++f) {
      solver.solveFrame(&frames[static_cast<std::size_t>(f) * 72], out.data());
      for (const SolveSummary& r : out) searches += r.global_search ? 1 : 0;
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["cpu_s_per_20s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                       benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["searches_per_20s"] = static_cast<double>(searches);
}
BENCHMARK(BM_GarbageAmplitudes)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->Iterations(1);

// Cold start (global search + refinement) on random poses over the 150 mm ball, 1 digit noise.
void BM_ColdStart(benchmark::State& state) {
  const SolverOptions options;
  const Ag500Model model;
  GlobalSearch search(model, options);
  ChannelTracker tracker(search, model, options);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<Vec6> amps(2000);
  for (auto& a : amps) {
    const SensorPose p = test::randomPose(rng, 150);
    a = model.amplitudes(p.p_mm, p.axis);
    for (int k = 0; k < 6; ++k) a[k] += test::kDigit * gauss(rng);
  }
  std::size_t i = 0;
  long count = 0;
  for (auto _ : state) {
    tracker.reset();
    const SolveSummary r = tracker.solve(amps[i++ % amps.size()]);
    benchmark::DoNotOptimize(r);
    ++count;
  }
  state.SetItemsProcessed(count);
  state.counters["grid_points"] = static_cast<double>(search.gridPoints());
}
BENCHMARK(BM_ColdStart)->Unit(benchmark::kMicrosecond);

// `emalive solve` on one hour of 12-channel 200 Hz data (720,000 frames, 207 MB in, 242 MB
// out), one thread, file reading and writing included.
void BM_SolveCommandOneHour(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / ("emalive-bench-solve-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  const auto amp = dir / "hour.amp", pos = dir / "hour.pos";
  {
    const int n = 3600 * 200;
    emalive::protocol::SweepHeader h;
    h.format = emalive::protocol::SweepFormat::Ag500Amp;
    emalive::protocol::AmpStreamWriter w(amp.string(), h);
    SimOptions o;
    o.seed = 99;
    SessionSimulator sim(mngu0Layout(), o);
    std::vector<float> frame(72);
    for (int s = 0; s < n; ++s) {
      const SimSample& x = sim.next();
      for (int k = 0; k < 72; ++k) frame[k] = static_cast<float>(x.amp[k]);
      w.write(frame.data());
    }
    w.close();
  }
  const std::string cmd = std::string(EMALIVE_CLI) + " solve " + amp.string() + " " + pos.string() + " --threads " +
                          std::to_string(state.range(0)) + " 2>/dev/null";
  rusage before{}, after{};
  getrusage(RUSAGE_CHILDREN, &before);
  for (auto _ : state) {
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("emalive solve failed");
  }
  getrusage(RUSAGE_CHILDREN, &after);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  // CPU time of the command itself (user + system): the figure on a busy machine.
  state.counters["command_cpu_s"] = seconds(after.ru_utime) - seconds(before.ru_utime) + seconds(after.ru_stime) -
                                    seconds(before.ru_stime);
  state.counters["x_real_time"] = benchmark::Counter(3600.0, benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_SolveCommandOneHour)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
