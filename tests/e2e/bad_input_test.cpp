// The bad-input table of docs/bad-input.md, driven through the built
// `ankletune` binary (issue 20): for every case the command exits 1 (not 0,
// not a crash, not killed by the 10 s timeout), prints the documented
// message, and leaves every file of the work directory byte for byte as it
// was. Classes: outputs that would destroy an input or a foreign file,
// non-finite and absurd numbers in every reader, pathological shapes, and
// messages that point the right way. Skips when the binary is not built.
#include <sys/wait.h>

#include <array>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"

namespace {

namespace fs = std::filesystem;
namespace datasets = ankletune::datasets;

const fs::path kBinary = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";
const fs::path kExample = fs::path(ANKLETUNE_SOURCE_DIR) / "datasets" / "example";
constexpr int kTimeoutS = 10;

struct Result {
  int exit_code = -1;
  std::string output;
};

// Runs in `dir` under timeout(1): exit 124 means it hung, >= 128 a signal.
Result RunIn(const fs::path& dir, const std::string& args) {
  Result r;
  const std::string cmd = "cd '" + dir.string() + "' && timeout " + std::to_string(kTimeoutS) +
                          " '" + kBinary.string() + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// The file with the cell at 1-based (line, column) replaced by `text`.
std::string WithCell(const fs::path& csv, size_t line, size_t column, const std::string& text) {
  std::istringstream in(datasets::ReadFile(csv));
  std::string out, l;
  for (size_t n = 1; std::getline(in, l); ++n) {
    if (n == line) {
      std::vector<std::string> cells;
      std::stringstream ss(l);
      for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
      cells.at(column - 1) = text;
      l.clear();
      for (size_t i = 0; i < cells.size(); ++i) l += (i ? "," : "") + cells[i];
    }
    out += l + "\n";
  }
  return out;
}

std::string WithLine(const std::string& text, const std::string& key, const std::string& line) {
  std::istringstream in(text);
  std::string out, l;
  while (std::getline(in, l)) out += (l.rfind(key, 0) == 0 ? line : l) + "\n";
  return out;
}

void CopySession(const fs::path& to) { fs::copy(kExample / "session_example", to, fs::copy_options::recursive); }

std::map<std::string, std::string> Snapshot(const fs::path& dir) {
  std::map<std::string, std::string> h;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (e.is_directory()) {
      h[rel] = "dir";
      continue;
    }
    // Size and modification time always; the content too unless the file
    // is one of the multi-megabyte shape cases (hashing those per case
    // would dominate the test's time).
    const auto size = fs::file_size(e.path());
    h[rel] = std::to_string(size) + "@" +
             std::to_string(fs::last_write_time(e.path()).time_since_epoch().count()) +
             (size < (1u << 20) ? ":" + datasets::HashFileFnv1a64(e.path()) : "");
  }
  return h;
}

constexpr const char* kSyntheticJob = R"(source = "synthetic"
evaluations = 6
seeds_per_evaluation = 1
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 25
start = 15
[synthetic]
optimum = [12.5]
noise_sd = 0.002
)";

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(kBinary)) return;
    work_ = fs::temp_directory_path() / ("ankletune_bad_input_" + std::to_string(::getpid()));
    fs::remove_all(work_);
    fs::create_directories(work_);
    const fs::path w = work_;
    CopySession(w / "S");
    fs::copy_file(kExample / "calibration_sweep.csv", w / "sweep.csv");
    fs::copy_file(kExample / "maps" / "moore2013_treadmill.toml", w / "map.toml");
    fs::copy_file(fs::path(ANKLETUNE_SOURCE_DIR) / "examples" / "sim_tc_rigid.toml", w / "sim.toml");
    Write(w / "job.toml", kSyntheticJob);
    Write(w / "run.toml", "[fit_lut]\nsweeps = [\"sweep.csv\"]\n");
    Write(w / "foreign" / "notes.txt", "the user's own notes\n");
    Write(w / "afile", "a file, not a directory\n");
    Write(w / "runout" / "fit_lut" / "notes.txt", "the user's own notes\n");
    ASSERT_EQ(RunIn(w, "fit-lut sweep.csv --out lut --grid 8x8").exit_code, 0);
    ASSERT_EQ(RunIn(w, "export lut/lut.json --format json --out p.json").exit_code, 0);
    ASSERT_EQ(RunIn(w, "export p.json --format bin --out p.bin").exit_code, 0);
    ASSERT_EQ(RunIn(w, "analyze S --out res --no-stability").exit_code, 0);
    {
      const std::string analysis = datasets::ReadFile(w / "res" / "analysis.json");
      const size_t at = analysis.find("\"speed_m_per_s\": ") + std::string("\"speed_m_per_s\": ").size();
      Write(w / "res_ovf" / "analysis.json",
            analysis.substr(0, at) + "1e999" + analysis.substr(analysis.find_first_of(",\n", at)));
    }

    // Class 2: non-finite and absurd numbers, one per reader.
    const fs::path sweep = w / "sweep.csv";
    Write(w / "sweep_inf.csv", WithCell(sweep, 500, 4, "inf"));
    Write(w / "sweep_big.csv", WithCell(sweep, 500, 4, "1e300"));
    Write(w / "sweep_ovf.csv", WithCell(sweep, 500, 4, "1e999"));
    Write(w / "sweep_300.csv", WithCell(sweep, 500, 4, "1" + std::string(300, '0')));
    Write(w / "sweep_nan_time.csv", WithCell(sweep, 20, 1, "-inf"));
    Write(w / "sweep_deg.csv", WithCell(sweep, 30, 3, "1e5"));
    CopySession(w / "S_inf");
    Write(w / "S_inf" / "prosthesis.csv", WithCell(kExample / "session_example" / "prosthesis.csv", 100, 2, "inf"));
    CopySession(w / "S_big");
    Write(w / "S_big" / "prosthesis.csv", WithCell(kExample / "session_example" / "prosthesis.csv", 100, 4, "1e300"));
    CopySession(w / "S_marker");
    Write(w / "S_marker" / "markers.csv", WithCell(kExample / "session_example" / "markers.csv", 50, 2, "-inf"));
    CopySession(w / "S_cop");
    Write(w / "S_cop" / "cop.csv", WithCell(kExample / "session_example" / "cop.csv", 40, 4, "1e12"));
    CopySession(w / "S_mass");
    Write(w / "S_mass" / "session.toml",
          WithLine(datasets::ReadFile(kExample / "session_example" / "session.toml"), "mass_kg", "mass_kg = inf"));
    const std::string params = datasets::ReadFile(w / "p.json");
    const auto with_kd = [&](const std::string& v) {
      const size_t at = params.find("\"k_d_nm_per_deg\": ");
      const size_t start = at + std::string("\"k_d_nm_per_deg\": ").size();
      return params.substr(0, start) + v + params.substr(params.find_first_of(",\n", start));
    };
    Write(w / "p_ovf.json", with_kd("1e999"));
    Write(w / "p_kd.json", with_kd("1e38"));
    Write(w / "p_nan.json", with_kd("NaN"));
    Write(w / "job_nan.toml", WithLine(kSyntheticJob, "noise_sd", "noise_sd = nan"));
    Write(w / "job_inf.toml", WithLine(kSyntheticJob, "start", "start = inf"));
    Write(w / "map_big.toml", WithLine(datasets::ReadFile(w / "map.toml"), "mass_kg",
                                       "mass_kg = -1e300"));
    Write(w / "sim_nan.toml", WithLine(datasets::ReadFile(w / "sim.toml"), "speed_m_per_s",
                                       "speed_m_per_s = nan"));

    // An imported CSV table (the real Moore 2013 recording, when present)
    // with one cell of COM_x (line 301, column 22) non-finite or 300 digits.
    const fs::path moore = fs::path(ANKLETUNE_REALDATA_DIR) / "moore2013_UnpertPre_data.csv";
    if (fs::exists(moore)) {
      fs::copy_file(fs::path(ANKLETUNE_REALDATA_DIR) / "moore2013_UnpertPre_event.csv",
                    w / "moore2013_UnpertPre_event.csv");
      Write(w / "moore_inf.csv", WithCell(moore, 301, 22, "inf"));
      Write(w / "moore_300.csv", WithCell(moore, 301, 22, "1" + std::string(300, '0')));
    }

    // Class 3: pathological shapes.
    {
      std::string wide;
      wide.reserve(8u << 20);
      for (int i = 0; i < 1000000; ++i) wide += (i ? ",c" : "c") + std::to_string(i);
      Write(w / "sweep_wide.csv", wide + "\n1\n");
      Write(w / "sweep_long.csv", "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n" +
                                      std::string(17u << 20, '1') + "\n");
    }
    // Class 4: a directory where a file belongs.
    CopySession(w / "S_dirtoml");
    fs::remove(w / "S_dirtoml" / "session.toml");
    fs::create_directories(w / "S_dirtoml" / "session.toml");
  }
  static void TearDownTestSuite() {
    if (!work_.empty()) fs::remove_all(work_);
  }
  void SetUp() override {
    if (!fs::exists(kBinary)) GTEST_SKIP() << "no " << kBinary << " (build target ankletune)";
  }

  // Exit 1 (push: its verdict, exit 2 "not applied", nothing sent),
  // `message` in the output, no file of the work directory changed.
  void ExpectRefused(const std::string& args, const std::string& message) {
    SCOPED_TRACE("ankletune " + args);
    const auto before = Snapshot(work_);
    const Result r = RunIn(work_, args);
    const bool push = args.rfind("push ", 0) == 0;
    EXPECT_EQ(r.exit_code, push ? 2 : 1) << r.output;
    EXPECT_NE(r.output.find(push ? "not applied: " : ": error: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << "expected: " << message << "\n" << r.output;
    // ANKLETUNE_BAD_INPUT_TABLE=FILE appends the row docs/bad-input.md shows.
    if (const char* table = std::getenv("ANKLETUNE_BAD_INPUT_TABLE")) {
      std::string line = r.output.substr(0, r.output.find('\n'));
      const size_t err = r.output.find("ankletune ");
      if (err != std::string::npos) {
        const size_t at = r.output.rfind("ankletune ", r.output.find(": error: "));
        line = r.output.substr(at, r.output.find('\n', at) - at);
      }
      const std::string tmp = work_.string() + "/";
      for (size_t at = line.find(tmp); at != std::string::npos; at = line.find(tmp)) line.erase(at, tmp.size());
      std::ofstream(table, std::ios::app) << "| `ankletune " << args << "` | " << r.exit_code << " | "
                                          << line << " |\n";
    }
    const auto after = Snapshot(work_);
    for (const auto& [file, hash] : before) {
      const auto it = after.find(file);
      EXPECT_TRUE(it != after.end() && it->second == hash) << file << " changed or removed";
    }
    for (const auto& [file, hash] : after) {
      EXPECT_TRUE(before.count(file)) << file << " was created";
    }
  }

  static fs::path work_;
};

fs::path BadInput::work_;

TEST_F(BadInput, OutputsNeverDestroyInputsOrForeignFiles) {
  ExpectRefused("analyze S --out S", "--out 'S' is the same path as the session 'S'");
  ExpectRefused("analyze S --out S/results", "--out 'S/results' lies inside the session 'S'");
  ExpectRefused("analyze S/ --out .", "--out '.' contains the session 'S/'");
  ExpectRefused("analyze S --out foreign",
                "--out 'foreign' holds 1 file(s) no ankletune command wrote there (notes.txt)");
  ExpectRefused("analyze S --out afile", "--out 'afile' is an existing file, not a directory");
  ExpectRefused("fit-lut sweep.csv --out .", "--out '.' contains the sweep 'sweep.csv'");
  ExpectRefused("fit-lut sweep.csv --out sweep.csv", "is the same path as the sweep 'sweep.csv'");
  ExpectRefused("fit-lut sweep.csv --out foreign", "no ankletune command wrote there (notes.txt)");
  ExpectRefused("import sweep.csv --map map.toml --out .", "--out '.' contains the recording 'sweep.csv'");
  ExpectRefused("import sweep.csv --map map.toml --out foreign", "no ankletune command wrote there");
  ExpectRefused("import sweep.csv --map map.toml --out new --report map.toml",
                "--report 'map.toml' is the same path as the --map 'map.toml'");
  ExpectRefused("export p.json --format bin --out p.json", "--out 'p.json' is the same path as the source");
  ExpectRefused("export lut/lut.json --format json --out lut/lut.json", "is the same path as the source");
  ExpectRefused("export lut/lut.json --format json --params p.json --out p.json",
                "--out 'p.json' is the same path as the --params 'p.json'");
  ExpectRefused("export p.json --format json --out foreign", "--out 'foreign' is an existing directory");
  ExpectRefused("push p.bin --iface sim --log p.bin", "--log 'p.bin' is the same path as the parameter file");
  ExpectRefused("push p.bin --replay sweep.csv --log sweep.csv", "is the same path as the --replay");
  ExpectRefused("rollback --replay sweep.csv --log sweep.csv", "is the same path as the --replay");
  ExpectRefused("compare S --baseline S --out S", "--out 'S' is the same path as the session 'S'");
  ExpectRefused("report lut --out lut", "--out 'lut' is the same path as the result directory 'lut'");
  ExpectRefused("report lut --out foreign", "no ankletune command wrote there (notes.txt)");
  ExpectRefused("simulate sim.toml --out .", "--out '.' contains the config 'sim.toml'");
  ExpectRefused("simulate sim.toml --out afile", "--out 'afile' is an existing file, not a directory");
  ExpectRefused("tune job.toml --out .", "--out '.' contains the job 'job.toml'");
  ExpectRefused("run run.toml --out .", "contains the job 'run.toml'");
  ExpectRefused("run run.toml --out foreign/..", "contains the job 'run.toml'");
  ExpectRefused("run run.toml --out runout",
                "runout/fit_lut holds 1 file(s) no ankletune run wrote there (notes.txt)");
}

TEST_F(BadInput, NonFiniteAndAbsurdNumbersNameFileLineColumn) {
  ExpectRefused("validate sweep_inf.csv", "sweep_inf.csv:500:4: column 'moment_nm': inf is not finite");
  ExpectRefused("fit-lut sweep_inf.csv --out o", "sweep_inf.csv:500:4: column 'moment_nm': inf is not finite");
  ExpectRefused("validate sweep_big.csv",
                "sweep_big.csv:500:4: column 'moment_nm': 1e300 is outside the plausible range "
                "-10000..10000 N·m");
  ExpectRefused("fit-lut sweep_big.csv --out o", "sweep_big.csv:500:4: column 'moment_nm': 1e300");
  ExpectRefused("validate sweep_ovf.csv", "sweep_ovf.csv:500:4: column 'moment_nm': 1e999 is not finite");
  ExpectRefused("validate sweep_300.csv", "sweep_300.csv:500:4: column 'moment_nm': 100000000000... "
                                          "(1e+300) is outside the plausible range");
  ExpectRefused("validate sweep_nan_time.csv", "sweep_nan_time.csv:20:1: column 'time_s': -inf is not finite");
  ExpectRefused("validate sweep_deg.csv",
                "sweep_deg.csv:30:3: column 'ankle_angle_deg': 1e5 is outside the plausible range -720..720 deg");
  ExpectRefused("validate S_inf", "prosthesis.csv:100:2: column 'ankle_angle_deg': inf is not finite");
  ExpectRefused("analyze S_inf --out o", "prosthesis.csv:100:2: column 'ankle_angle_deg': inf is not finite");
  ExpectRefused("analyze S_big --out o", "prosthesis.csv:100:4: column 'ankle_moment_nm': 1e300 is outside");
  ExpectRefused("validate S_marker", "markers.csv:50:2: column 'LASI_x_mm': -inf is not finite");
  ExpectRefused("validate S_cop", "cop.csv:40:4: column");
  ExpectRefused("validate S_mass", "mass_kg: inf, expected a number in 10..300 kg");
  ExpectRefused("inspect p_ovf.json", "p_ovf.json:");
  ExpectRefused("inspect p_ovf.json", "key 'k_d_nm_per_deg': 1e999 is not finite");
  ExpectRefused("export p_ovf.json --format bin --out x.bin", "key 'k_d_nm_per_deg': 1e999 is not finite");
  ExpectRefused("inspect p_kd.json", "1e+38 N·m/deg is outside the float range");
  ExpectRefused("push p_kd.json --iface sim", "1e+38 N·m/deg is outside the float range");
  ExpectRefused("inspect p_nan.json", "not valid JSON");
  ExpectRefused("tune job_nan.toml --out o", "synthetic.noise_sd: nan is not finite");
  ExpectRefused("tune job_inf.toml --out o", "start: inf is not finite");
  ExpectRefused("import sweep.csv --map map_big.toml --out o",
                "subject.mass_kg: -1e+300 is outside the plausible range 0..1000 kg");
  ExpectRefused("simulate sim_nan.toml --out o", "speed_m_per_s: nan is not finite");
  ExpectRefused("report res_ovf --out o", "key 'speed_m_per_s': 1e999 is not finite");
  if (fs::exists(work_ / "moore_inf.csv")) {
    ExpectRefused("import moore_inf.csv --map map.toml --out o",
                  "moore_inf.csv:301:22: column 'COM_x': inf is not finite");
    // The raw column carries no unit; the session it would become does.
    ExpectRefused("import moore_300.csv --map map.toml --out o",
                  "the imported session would not read back, nothing written: o/markers.csv:301:3: "
                  "column 'COM_y_mm': 100000000000... (1e+303) is outside the plausible range");
  }
}

TEST_F(BadInput, PathologicalShapesAreRefusedQuickly) {
  ExpectRefused("validate sweep_wide.csv", "sweep_wide.csv:1: header of 1000000 columns, at most 65536 allowed");
  ExpectRefused("fit-lut sweep_wide.csv --out o", "header of 1000000 columns");
  ExpectRefused("validate sweep_long.csv", "sweep_long.csv:2: line of 17825792 bytes, at most 16777216 allowed");
}

TEST_F(BadInput, MessagesPointTheRightWay) {
  ExpectRefused("validate S_dirtoml", "session.toml: is a directory, expected a file");
  ExpectRefused("analyze S_dirtoml --out o", "session.toml: is a directory, expected a file");
  ExpectRefused("push p.json --replay .", ".: is a directory, expected a file");
  ExpectRefused("rollback --iface sim", "no set was committed before the active one");
}

}  // namespace
