// Butterworth design and zero-phase filtering against scipy.signal (Debian's
// /usr/bin/python3 with python3-scipy, called from the fixture; the tests
// skip with a message when it is absent), plus closed-form checks that need
// no Python: the 1st-order bilinear Butterworth and DC/step behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <unistd.h>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "gait/butterworth.h"
#include "gait/filtfilt.h"

namespace ankletune::gait {
namespace {

constexpr double kRelTolerance = 1e-9;
constexpr char kPython[] = "/usr/bin/python3";

bool HaveScipy() {
  static const bool have =
      std::system("/usr/bin/python3 -c 'import scipy.signal' >/dev/null 2>&1") == 0;
  return have;
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("ankletune_filtfilt_" + std::to_string(::getpid()) + "_" + name);
}

struct Design {
  int order;
  double cutoff_hz, rate_hz;
};
const std::vector<Design> kDesigns = {{1, 5.0, 100.0}, {2, 5.0, 100.0}, {4, 5.0, 100.0},
                           {2, 10.0, 100.0}, {3, 12.0, 65.0}, {6, 20.0, 100.0}};

std::vector<double> RandomSignal(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> x(n);
  double walk = 0.0;
  for (auto& v : x) {
    walk += 0.1 * g(rng);
    v = walk + g(rng);
  }
  return x;
}

std::vector<double> StepSignal(size_t n) {
  std::vector<double> x(n);
  for (size_t i = 0; i < n; ++i) x[i] = i < n / 3 ? 0.5 : (i < 2 * n / 3 ? 3.0 : -1.0);
  return x;
}

std::vector<std::vector<double>> Signals() {
  return {RandomSignal(1000, 7), StepSignal(600), RandomSignal(40, 11)};
}

// The scipy reference for every design and signal, computed by one Python
// run (interpreter start-up dominates): key -> values. Keys:
// "b<d>", "a<d>", "zi<d>", "ff<d>_<s>", "lf<d>_<s>" for design d, signal s.
const std::map<std::string, std::vector<double>>& ScipyReference(
    const std::vector<Design>& designs, const std::vector<std::vector<double>>& signals) {
  static std::map<std::string, std::vector<double>> ref;
  if (!ref.empty()) return ref;
  const auto py = TempPath("s.py"), out = TempPath("out.txt");
  std::vector<std::filesystem::path> inputs;
  for (size_t s = 0; s < signals.size(); ++s) {
    inputs.push_back(TempPath("in" + std::to_string(s) + ".txt"));
    std::ofstream f(inputs.back());
    f.precision(17);
    for (double v : signals[s]) f << v << "\n";
  }
  {
    std::ofstream f(py);
    f.precision(17);
    f << "import sys, numpy as np, scipy.signal as sg\n"
      << "out = open(sys.argv[1], 'w')\n"
      << "def put(k, v):\n"
      << "    v = np.asarray(v, dtype=float).ravel()\n"
      << "    out.write(k + ' ' + str(len(v)) + ' ' + ' '.join(repr(float(t)) for t in v) + '\\n')\n"
      << "xs = [np.loadtxt(p, ndmin=1) for p in sys.argv[2:]]\n";
    for (size_t d = 0; d < designs.size(); ++d) {
      f << "b, a = sg.butter(" << designs[d].order << ", " << designs[d].cutoff_hz << " / ("
        << designs[d].rate_hz << " / 2))\n"
        << "put('b" << d << "', b); put('a" << d << "', a); put('zi" << d
        << "', sg.lfilter_zi(b, a))\n"
        << "for s, x in enumerate(xs):\n"
        << "    put('lf" << d << "_%d' % s, sg.lfilter(b, a, x))\n"
        << "    if len(x) > 3 * len(a): put('ff" << d << "_%d' % s, sg.filtfilt(b, a, x))\n";
    }
  }
  std::string cmd = std::string(kPython) + " " + py.string() + " " + out.string();
  for (const auto& p : inputs) cmd += " " + p.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream f(out);
  std::string key;
  size_t n = 0;
  while (f >> key >> n) {
    std::vector<double> v(n);
    for (auto& x : v) f >> x;
    ref[key] = v;
  }
  std::filesystem::remove(py);
  std::filesystem::remove(out);
  for (const auto& p : inputs) std::filesystem::remove(p);
  return ref;
}

void ExpectRelClose(const std::vector<double>& got, const std::vector<double>& want,
                    double scale_floor = 1e-12) {
  ASSERT_EQ(got.size(), want.size());
  double scale = scale_floor;
  for (double w : want) scale = std::max(scale, std::abs(w));
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_NEAR(got[i], want[i], kRelTolerance * scale) << "at " << i;
  }
}

TEST(Butterworth, FirstOrderMatchesClosedFormBilinear) {
  // H(s) = wc/(s + wc), s = 2fs(1 - z^-1)/(1 + z^-1) with fs = 2 and
  // wc = 4 tan(pi Wn / 2): b = [g, g], a = [1, (wc - 4)/(wc + 4)], g = wc/(wc + 4).
  constexpr double kPi = 3.14159265358979323846;
  const double wn = 5.0 / 50.0;
  const double wc = 4.0 * std::tan(kPi * wn / 2.0);
  const IirCoefficients c = ButterworthLowPass(1, 5.0, 100.0);
  ASSERT_EQ(c.b.size(), 2u);
  ASSERT_EQ(c.a.size(), 2u);
  EXPECT_NEAR(c.b[0], wc / (wc + 4.0), 1e-15);
  EXPECT_NEAR(c.b[1], wc / (wc + 4.0), 1e-15);
  EXPECT_NEAR(c.a[0], 1.0, 1e-15);
  EXPECT_NEAR(c.a[1], (wc - 4.0) / (wc + 4.0), 1e-15);
}

TEST(Butterworth, UnitDcGainAndHalfPowerAtCutoff) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kGainTolerance = 1e-12;
  for (const Design& d : kDesigns) {
    const IirCoefficients c = ButterworthLowPass(d.order, d.cutoff_hz, d.rate_hz);
    double nb = 0.0, na = 0.0;
    for (double v : c.b) nb += v;
    for (double v : c.a) na += v;
    EXPECT_NEAR(nb / na, 1.0, kGainTolerance) << d.order;
    const double w = 2.0 * kPi * d.cutoff_hz / d.rate_hz;
    std::complex<double> hb = 0.0, ha = 0.0;
    for (size_t k = 0; k < c.b.size(); ++k) hb += c.b[k] * std::polar(1.0, -w * double(k));
    for (size_t k = 0; k < c.a.size(); ++k) ha += c.a[k] * std::polar(1.0, -w * double(k));
    EXPECT_NEAR(std::abs(hb / ha), 1.0 / std::sqrt(2.0), kGainTolerance) << d.order;
  }
}

TEST(Butterworth, MatchesScipyButter) {
  if (!HaveScipy()) GTEST_SKIP() << "/usr/bin/python3 with scipy not found (scripts/setup installs python3-scipy)";
  const auto& ref = ScipyReference(kDesigns, Signals());
  for (size_t d = 0; d < kDesigns.size(); ++d) {
    const IirCoefficients c =
        ButterworthLowPass(kDesigns[d].order, kDesigns[d].cutoff_hz, kDesigns[d].rate_hz);
    // Relative per coefficient group: b is tiny for low cutoffs.
    ExpectRelClose(c.b, ref.at("b" + std::to_string(d)), 0.0);
    ExpectRelClose(c.a, ref.at("a" + std::to_string(d)));
  }
}

TEST(FiltFilt, MatchesScipyOnRandomAndStepSignals) {
  if (!HaveScipy()) GTEST_SKIP() << "/usr/bin/python3 with scipy not found (scripts/setup installs python3-scipy)";
  const auto signals = Signals();
  const auto& ref = ScipyReference(kDesigns, signals);
  size_t compared = 0;
  for (size_t d = 0; d < kDesigns.size(); ++d) {
    const IirCoefficients c =
        ButterworthLowPass(kDesigns[d].order, kDesigns[d].cutoff_hz, kDesigns[d].rate_hz);
    for (size_t s = 0; s < signals.size(); ++s) {
      const std::string key = "ff" + std::to_string(d) + "_" + std::to_string(s);
      if (ref.count(key) == 0) {
        EXPECT_THROW(FiltFilt(c, signals[s]), std::invalid_argument);
        continue;
      }
      ExpectRelClose(FiltFilt(c, signals[s]), ref.at(key));
      ++compared;
    }
  }
  EXPECT_GE(compared, 15u);
}

TEST(FiltFilt, LFilterAndZiMatchScipy) {
  if (!HaveScipy()) GTEST_SKIP() << "/usr/bin/python3 with scipy not found";
  const auto signals = Signals();
  const auto& ref = ScipyReference(kDesigns, signals);
  for (size_t d = 0; d < kDesigns.size(); ++d) {
    const IirCoefficients c =
        ButterworthLowPass(kDesigns[d].order, kDesigns[d].cutoff_hz, kDesigns[d].rate_hz);
    ExpectRelClose(LFilterZi(c), ref.at("zi" + std::to_string(d)));
    ExpectRelClose(LFilter(c, signals[0]), ref.at("lf" + std::to_string(d) + "_0"));
  }
}

TEST(FiltFilt, ConstantSignalIsUnchanged) {
  // Steady-state initial conditions make a constant pass through exactly.
  constexpr double kTolerance = 1e-10;
  const IirCoefficients c = ButterworthLowPass(4, 5.0, 100.0);
  const std::vector<double> y = FiltFilt(c, std::vector<double>(200, 2.5));
  for (double v : y) EXPECT_NEAR(v, 2.5, kTolerance);
}

TEST(FiltFilt, LinearRampIsUnchanged) {
  // A unit-DC-gain zero-phase filter passes a ramp unchanged: the forward
  // and backward group delays cancel.
  constexpr double kTolerance = 1e-8;
  const IirCoefficients c = ButterworthLowPass(2, 5.0, 100.0);
  std::vector<double> x(300);
  for (size_t i = 0; i < x.size(); ++i) x[i] = 0.3 * double(i) - 4.0;
  const std::vector<double> y = FiltFilt(c, x);
  // Away from the ends: the step-shaped initial state leaves a transient
  // there that a ramp does not cancel.
  for (size_t i = 100; i < 200; ++i) EXPECT_NEAR(y[i], x[i], kTolerance) << i;
}

TEST(FiltFilt, TooShortSignalThrows) {
  const IirCoefficients c = ButterworthLowPass(4, 5.0, 100.0);
  EXPECT_THROW(FiltFilt(c, std::vector<double>(15, 1.0)), std::invalid_argument);
  EXPECT_NO_THROW(FiltFilt(c, std::vector<double>(16, 1.0)));
}

TEST(FiltFilt, FiniteRunsAreFilteredSeparately) {
  const IirCoefficients c = ButterworthLowPass(2, 5.0, 100.0);
  std::vector<double> x = RandomSignal(200, 5);
  std::vector<double> with_gap = x;
  for (size_t i = 100; i < 110; ++i) with_gap[i] = std::nan("");
  const std::vector<double> y = FiltFiltFinite(c, with_gap);
  const std::vector<double> head =
      FiltFilt(c, std::vector<double>(x.begin(), x.begin() + 100));
  for (size_t i = 0; i < 100; ++i) EXPECT_DOUBLE_EQ(y[i], head[i]);
  for (size_t i = 100; i < 110; ++i) EXPECT_TRUE(std::isnan(y[i]));
  // A short finite island (<= padlen) stays NaN instead of borrowing data.
  std::vector<double> island(100, std::nan(""));
  for (size_t i = 40; i < 45; ++i) island[i] = 1.0;
  for (double v : FiltFiltFinite(c, island)) EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace ankletune::gait
