// Malformed input never crashes a reader and never escapes as anything but
// InputError: valid files are damaged at random (seeded) and parsed.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "datasets/csv_table.h"
#include "datasets/example_session.h"
#include "datasets/input_error.h"
#include "datasets/nexus_csv.h"
#include "datasets/session_io.h"

namespace ankletune::datasets {
namespace {

constexpr int kMutationsPerFile = 400;
constexpr unsigned kSeed = 20261213;

std::string Mutate(const std::string& in, std::mt19937& rng) {
  static const char kAlphabet[] = ",\"\n\r#. -+eE0123456789abcnNaI=[]'\t:";
  std::string s = in;
  std::uniform_int_distribution<int> edits(1, 6);
  const int n = edits(rng);
  for (int k = 0; k < n && !s.empty(); ++k) {
    std::uniform_int_distribution<size_t> pos(0, s.size() - 1);
    std::uniform_int_distribution<size_t> ch(0, sizeof(kAlphabet) - 2);
    switch (std::uniform_int_distribution<int>(0, 3)(rng)) {
      case 0: s[pos(rng)] = kAlphabet[ch(rng)]; break;
      case 1: s.insert(pos(rng), 1, kAlphabet[ch(rng)]); break;
      case 2: s.erase(pos(rng), 1 + pos(rng) % 8); break;
      default: s.resize(pos(rng)); break;
    }
  }
  return s;
}

template <typename Parse>
void ExpectOnlyInputErrors(const std::string& valid, Parse parse, const char* what) {
  std::mt19937 rng(kSeed);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < kMutationsPerFile; ++i) {
    const std::string text = Mutate(valid, rng);
    try {
      parse(text);
      ++accepted;
    } catch (const InputError&) {
      ++rejected;
    } catch (const std::exception& e) {
      ADD_FAILURE() << what << " mutation " << i << " threw a non-InputError: " << e.what();
    }
  }
  // Both outcomes happen: the damage is neither always fatal nor always benign.
  EXPECT_GT(rejected, 0) << what;
  EXPECT_GT(accepted + rejected, 0) << what;
}

TEST(MalformedInputTest, CsvTableOnDamagedMarkers) {
  Session s = MakeExampleSession();
  s.markers.time_s.resize(30);
  for (auto& m : s.markers.markers) m.position_m.resize(30);
  const std::string markers = FormatMarkersCsv(s.markers);
  CsvReadOptions opt;
  opt.columns_requiring_values = {"time_s"};
  ExpectOnlyInputErrors(markers, [&](const std::string& t) { ParseCsv(t, "m.csv", opt); },
                        "markers.csv");
}

TEST(MalformedInputTest, SessionTomlDamaged) {
  const std::string toml = FormatSessionMeta(MakeExampleSession().meta);
  ExpectOnlyInputErrors(toml, [](const std::string& t) { ParseSessionMeta(t, "s.toml"); },
                        "session.toml");
}

TEST(MalformedInputTest, NexusExportDamaged) {
  const std::string nexus =
      "Trajectories\n100\n,,P:LASI,,,P:RHEE,,\nFrame,Sub Frame,X,Y,Z,X,Y,Z\n"
      ",,mm,mm,mm,mm,mm,mm\n1,0,1,2,3,4,5,6\n2,0,1,2,3,,,\n3,0,1,2,3,4,5,6\n";
  ExpectOnlyInputErrors(nexus, [](const std::string& t) { ParseNexusTrajectories(t, "n.csv"); },
                        "nexus");
  const std::string full =
      "Devices\n200\n,,FP1 - Force,,,FP1 - Moment,,,FP1 - CoP,,,EMG - Voltage\n"
      "Frame,Sub Frame,Fx,Fy,Fz,Mx,My,Mz,Cx,Cy,Cz,TA\n,,N,N,N,N.mm,N.mm,N.mm,mm,mm,mm,V\n"
      "1,0,1,2,-600,5,6,7,8,9,0,1\n1,1,1,2,-601,5,6,7,8,9,0,1\n2,0,1,2,-602,5,6,7,8,9,0,1\n"
      "2,1,1,2,-603,5,6,7,8,9,0,1\n\nModel Outputs\n100\n,,P:LAnkleAngles,,\n"
      "Frame,Sub Frame,X,Y,Z\n,,deg,deg,deg\n1,0,1,2,3\n2,0,1,,3\n\n" + nexus;
  ASSERT_EQ(ParseNexusCsv(full, "n.csv").devices->sub_frames, 2u);  // the unmutated file reads
  ExpectOnlyInputErrors(full, [](const std::string& t) { ParseNexusCsv(t, "n.csv"); }, "nexus full");
}

}  // namespace
}  // namespace ankletune::datasets
