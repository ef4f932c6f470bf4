// The main job's stage orchestration and input-hash cache (see run_job.h).
#include "app/run_job.h"
#include "app/generate_sessions.h"

#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "datasets/output_guard.h"
#include "datasets/session_io.h"
#include "datasets/units.h"
#include "sim/simulation_config.h"

extern char** environ;

namespace ankletune::app {
namespace {

namespace fs = std::filesystem;
using datasets::InputError;

constexpr const char* kStampFile = "stamp.txt";
constexpr const char* kLogFile = "log.txt";
constexpr size_t kLogTailBytes = 1500;

std::string Where(const fs::path& job, const std::string& key) {
  return job.string() + ": " + key;
}

void CheckKeys(const toml::table& t, const std::set<std::string>& allowed, const fs::path& job,
               const std::string& table) {
  for (const auto& [k, v] : t) {
    if (allowed.count(std::string(k.str())) == 0) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(Where(job, table.empty() ? std::string(k.str())
                                                : table + "." + std::string(k.str())) +
                       " (line " + std::to_string(k.source().begin.line) +
                       "): unknown key; expected one of " + list);
    }
  }
}

const toml::table* SubTable(const toml::table& root, const std::string& name, const fs::path& job) {
  const toml::node* n = root.get(name);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) throw InputError(Where(job, name) + ": expected a table [" + name + "]");
  return n->as_table();
}

std::vector<fs::path> PathList(const toml::table& t, const std::string& key, const fs::path& job,
                               const std::string& table) {
  std::vector<fs::path> out;
  const toml::node* n = t.get(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr) throw InputError(Where(job, table + "." + key) + ": expected an array of paths");
  for (const auto& e : *a) {
    const auto s = e.value<std::string>();
    if (!s) throw InputError(Where(job, table + "." + key) + ": entries must be path strings");
    fs::path p(*s);
    if (p.is_relative()) p = job.parent_path() / p;
    if (!fs::exists(p)) {
      throw InputError(Where(job, table + "." + key) + ": '" + *s + "' does not exist (resolved to " +
                       p.string() + ")");
    }
    out.push_back(fs::absolute(p).lexically_normal());
  }
  return out;
}

std::vector<double> NumberList(const toml::table& t, const std::string& key, const fs::path& job,
                               const std::string& table, std::vector<double> fallback, double lo,
                               double hi) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  const toml::array* a = n->as_array();
  if (a == nullptr || a->empty()) {
    throw InputError(Where(job, table + "." + key) + ": expected a non-empty array of numbers");
  }
  std::vector<double> out;
  for (const auto& e : *a) {
    const auto v = e.value<double>();
    if (!v || !(*v >= lo && *v <= hi)) {
      throw InputError(Where(job, table + "." + key) + ": entries must be numbers in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    out.push_back(*v);
  }
  return out;
}

template <typename T>
T Value(const toml::table& t, const std::string& key, const fs::path& job, const std::string& table,
        T fallback) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return fallback;
  const auto v = n->value<T>();
  if (!v) throw InputError(Where(job, table + "." + key) + ": wrong type");
  if constexpr (std::is_floating_point_v<T>) {
    datasets::RequireNumber(*v, {}, Where(job, table + "." + key), "value",
                            datasets::PlausibleRangeOf(key));
  }
  return *v;
}

std::string TableText(const toml::table* t) {
  if (t == nullptr) return "";
  std::ostringstream os;
  os << *t;
  return os.str();
}

// Hash of a file's bytes, or of every file under a directory (names and
// bytes, in sorted order), so a session directory is one input.
std::string HashPath(const fs::path& p) {
  if (!fs::is_directory(p)) return datasets::HashFileFnv1a64(p);
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(p)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::string acc;
  for (const auto& f : files) acc += fs::relative(f, p).string() + "=" + datasets::HashFileFnv1a64(f) + ";";
  return datasets::Fnv1a64Hex(acc);
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Tail(const fs::path& log) {
  std::string text;
  try {
    text = datasets::ReadFile(log);
  } catch (const std::exception&) {
    return "";
  }
  if (text.size() > kLogTailBytes) text = "..." + text.substr(text.size() - kLogTailBytes);
  return text;
}

class Runner {
 public:
  explicit Runner(const RunJobOptions& o) : o_(o) {}

  // Runs `body` into DIR/<name>/ unless its stamp holds `hash`.
  void Stage(const std::string& name, const std::string& hash,
             const std::function<void(const fs::path&)>& body) {
    const fs::path dir = o_.out_dir / name;
    const fs::path stamp = dir / kStampFile;
    StageOutcome s;
    s.name = name;
    s.input_hash = hash;
    const auto t0 = std::chrono::steady_clock::now();
    std::string old;
    if (fs::exists(stamp)) old = datasets::ReadFile(stamp);
    if (!o_.force && old == hash + "\n") {
      s.cached = true;
    } else {
      // A stage directory is this command's own; anything else there is the
      // user's and is not deleted.
      const std::vector<std::string> foreign = datasets::ForeignFiles(dir);
      if (!foreign.empty()) {
        throw InputError(dir.string() + " holds " + std::to_string(foreign.size()) +
                         " file(s) no ankletune run wrote there (" + foreign.front() +
                         (foreign.size() > 1 ? ", ..." : "") +
                         "): refusing to replace it; move them or choose another --out");
      }
      fs::remove_all(dir);
      fs::create_directories(dir);
      // Claims the whole stage tree until it is done, so a killed stage is
      // still recognised as ours next time.
      datasets::WriteFileAtomic(dir / datasets::kManifestName,
                                "ankletune run stage " + name + " (being written)\n*\n");
      if (o_.print) o_.print(name + ": running");
      current_ = name;
      body(dir);
      datasets::WriteFileAtomic(stamp, hash + "\n");
      datasets::WriteFileAtomic(dir / datasets::kManifestName, datasets::ManifestFor(dir));
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o_.print) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.1f s", s.seconds);
      o_.print(name + ": " + (s.cached ? "cached" : std::string("ran ") + buf) + "  [" + hash + "]");
    }
    outcomes_.push_back(s);
  }

  // Runs the ankletune binary with `args`; stdout and stderr go to
  // DIR/<stage>/log.txt (and stdout also to `stdout_file` when given).
  void Exec(const fs::path& dir, const std::vector<std::string>& args,
            const fs::path& stdout_file = {}) {
    const fs::path log = dir / kLogFile;
    const fs::path out = stdout_file.empty() ? log : stdout_file;
    {
      std::ofstream l(log, std::ios::app);
      l << "$ ankletune";
      for (const auto& a : args) l << ' ' << a;
      l << '\n';
    }
    std::vector<std::string> argv_s{o_.binary.string()};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, o_.binary.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) {
      throw std::runtime_error("stage " + current_ + ": cannot start " + o_.binary.string());
    }
    int status = 0;
    if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      std::string cmd = "ankletune";
      for (const auto& a : args) cmd += " " + a;
      std::string tail = Tail(log);
      if (out != log) tail = Tail(out) + tail;
      throw std::runtime_error("stage " + current_ + " failed (exit " + std::to_string(code) +
                               "): " + cmd + "\n" + tail + "outputs of the completed stages are kept in " +
                               o_.out_dir.string());
    }
  }

  // Appends `text` to DIR/log.txt: the stages that run in-process (generate,
  // summary) say there what they did, as the others log their command.
  void Log(const fs::path& dir, const std::string& text) {
    std::ofstream(dir / kLogFile, std::ios::app) << text;
  }

  std::vector<StageOutcome>& outcomes() { return outcomes_; }

 private:
  const RunJobOptions& o_;
  std::string current_;
  std::vector<StageOutcome> outcomes_;
};

std::vector<fs::path> ListSessions(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory() && fs::exists(e.path() / "session.toml")) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool IsTibiaSession(const fs::path& dir) {
  return datasets::ReadSession(dir).meta.controller.kind == datasets::ControllerKind::kTibia;
}

std::string Summary(const nlohmann::json& result) {
  std::ostringstream os;
  os << "| terrain | setting | K_d [N·m/deg] | K | B_d [N·m·s/deg] | cost J |\n"
     << "|---|---|---|---|---|---|\n";
  char buf[256];
  for (const auto& run : result.at("runs")) {
    std::string terrain;
    for (const auto& t : run.at("terrains")) terrain += (terrain.empty() ? "" : "+") + t.get<std::string>();
    const auto& cost = run.at("cost");
    const auto& x = run.at("optimum");
    auto num = [](const nlohmann::json& j, const char* k) -> std::string {
      return j.contains(k) && j[k].is_number() ? FormatNumber(j[k].get<double>()) : "-";
    };
    std::snprintf(buf, sizeof buf, "| %s kN/m | tuned | %s | %s | %s | %s |\n", terrain.c_str(),
                  num(x, "K_d_nm_per_deg").c_str(), num(x, "K").c_str(),
                  num(x, "B_d_nms_per_deg").c_str(), num(cost, "tuned").c_str());
    os << buf;
    std::snprintf(buf, sizeof buf, "| %s kN/m | TC (baseline) | - | - | - | %s |\n", terrain.c_str(),
                  num(cost, "tc").c_str());
    os << buf;
    for (const char* ac : {"ac10", "ac15", "ac20"}) {
      if (!cost.contains(ac)) continue;
      std::snprintf(buf, sizeof buf, "| %s kN/m | paper AC | %s | 0.45 | 0 | %s |\n",
                    terrain.c_str(), ac + 2, num(cost, ac).c_str());
      os << buf;
    }
  }
  os << "\nJ is the stability cost relative to TC (tuning/stability_cost.h); lower is more "
        "stable. Simulated source: every row re-measured on seeds the tuning never used. "
        "Logged source: the tuned row is the surrogate's prediction, TC and AC rows are the "
        "logged trials.\n";
  if (result.contains("stride_rule") && result["stride_rule"].contains("text"))
    os << "\nStrides: " << result["stride_rule"]["text"].get<std::string>() << ".\n";
  return os.str();
}

}  // namespace

std::vector<StageOutcome> RunJob(const RunJobOptions& options) {
  RunJobOptions o = options;
  o.out_dir = fs::absolute(o.out_dir).lexically_normal();
  const fs::path job = fs::absolute(o.job_file).lexically_normal();
  if (!fs::is_regular_file(job)) throw InputError(job.string() + ": job file not found");
  toml::table root;
  try {
    root = toml::parse(datasets::ReadFile(job), job.string());
  } catch (const toml::parse_error& e) {
    throw InputError(job.string() + ":" + std::to_string(e.source().begin.line) + ":" +
                     std::to_string(e.source().begin.column) + ": " + std::string(e.description()));
  }
  CheckKeys(root, {"generate", "fit_lut", "analyze", "compare", "tune", "export", "push", "report"},
            job, "");
  if (!fs::exists(o.binary)) throw InputError(o.binary.string() + ": ankletune binary not found");

  const toml::table* gen = SubTable(root, "generate", job);
  const toml::table* fit = SubTable(root, "fit_lut", job);
  const toml::table* ana = SubTable(root, "analyze", job);
  const toml::table* cmp = SubTable(root, "compare", job);
  const toml::table* tun = SubTable(root, "tune", job);
  const toml::table* exp = SubTable(root, "export", job);
  const toml::table* psh = SubTable(root, "push", job);
  const toml::table* rep = SubTable(root, "report", job);
  if (rep) CheckKeys(*rep, {"title", "alpha"}, job, "report");

  // Validate everything before any stage runs.
  GenerateSpec g;
  if (gen) {
    CheckKeys(*gen, {"source", "sim_config", "jobs", "seed", "strides", "subject_id", "mass_kg",
                     "terrains_kn_per_m", "k_d_nm_per_deg", "feedback_gain_k"}, job, "generate");
    g.source = Value<std::string>(*gen, "source", job, "generate", g.source);
    if (g.source != "simulated" && g.source != "synthetic") {
      throw InputError(Where(job, "generate.source") + ": '" + g.source +
                       "' is not one of simulated, synthetic");
    }
    if (gen->get("sim_config") != nullptr) {
      fs::path p(Value<std::string>(*gen, "sim_config", job, "generate", ""));
      if (p.is_relative()) p = job.parent_path() / p;
      if (!fs::is_regular_file(p)) {
        throw InputError(Where(job, "generate.sim_config") + ": " + p.string() + " does not exist");
      }
      g.sim_config = fs::absolute(p).lexically_normal();
      // A bad base config is refused now, before any stage runs.
      if (g.source == "simulated") sim::LoadSimulationConfig(g.sim_config);
    }
    g.jobs = static_cast<int>(Value<int64_t>(*gen, "jobs", job, "generate", g.jobs));
    if (g.jobs < 1 || g.jobs > 64) {
      throw InputError(Where(job, "generate.jobs") + ": " + std::to_string(g.jobs) + " is outside 1..64");
    }
    g.seed = static_cast<unsigned>(Value<int64_t>(*gen, "seed", job, "generate", g.seed));
    g.strides = static_cast<int>(Value<int64_t>(*gen, "strides", job, "generate", g.strides));
    if (g.strides < 20 || g.strides > 2000) {
      throw InputError(Where(job, "generate.strides") + ": " + std::to_string(g.strides) +
                       " is outside 20..2000");
    }
    g.subject_id = Value<std::string>(*gen, "subject_id", job, "generate", g.subject_id);
    g.mass_kg = Value<double>(*gen, "mass_kg", job, "generate", g.mass_kg);
    g.feedback_gain_k = Value<double>(*gen, "feedback_gain_k", job, "generate", g.feedback_gain_k);
    g.terrains_kn_per_m = NumberList(*gen, "terrains_kn_per_m", job, "generate", g.terrains_kn_per_m, 1.0, 1e4);
    g.k_d_nm_per_deg = NumberList(*gen, "k_d_nm_per_deg", job, "generate", g.k_d_nm_per_deg, 0.5, 50.0);
  }
  std::vector<fs::path> sweeps;
  if (fit) {
    CheckKeys(*fit, {"sweeps", "grid", "robust"}, job, "fit_lut");
    sweeps = PathList(*fit, "sweeps", job, "fit_lut");
    if (sweeps.empty()) throw InputError(Where(job, "fit_lut.sweeps") + ": needs at least one sweep");
  }
  std::vector<fs::path> listed_sessions;
  bool no_stability = false;
  if (ana) {
    CheckKeys(*ana, {"sessions", "no_stability"}, job, "analyze");
    listed_sessions = PathList(*ana, "sessions", job, "analyze");
    no_stability = Value<bool>(*ana, "no_stability", job, "analyze", false);
  }
  if ((ana || cmp || tun) && listed_sessions.empty() && gen == nullptr) {
    throw InputError(Where(job, "analyze.sessions") +
                     ": no sessions: list them or add a [generate] table");
  }
  if (cmp) CheckKeys(*cmp, {"alpha"}, job, "compare");
  if (exp) CheckKeys(*exp, {"format", "subject", "set_id", "generation"}, job, "export");
  const std::string format = exp ? Value<std::string>(*exp, "format", job, "export", "bin") : "bin";
  if (format != "bin" && format != "json" && format != "header") {
    throw InputError(Where(job, "export.format") + ": '" + format + "' is not one of bin, json, header");
  }
  if (psh) CheckKeys(*psh, {"iface", "node", "log", "fd"}, job, "push");
  if ((exp && !tun) || (psh && !exp)) {
    throw InputError(job.string() + ": [export] needs [tune] and [push] needs [export]");
  }

  {
    datasets::OutputGuard guard;
    guard.Input(o.job_file, "job");
    for (const auto& s : sweeps) guard.Input(s, "fit_lut.sweeps");
    for (const auto& s : listed_sessions) guard.Input(s, "analyze.sessions");
    if (!g.sim_config.empty()) guard.Input(g.sim_config, "generate.sim_config");
    guard.OutputDirectoryKeepingFiles("--out", o.out_dir).Check();
  }
  Runner r(o);
  fs::create_directories(o.out_dir);
  const std::string version = "ankletune run 1\n";

  // generate
  std::string sessions_hash;
  std::vector<fs::path> sessions = listed_sessions;
  if (gen) {
    const std::string h = datasets::Fnv1a64Hex(
        version + "generate\n" + TableText(gen) +
        (g.sim_config.empty() ? std::string() : "sim_config=" + HashPath(g.sim_config)));
    r.Stage("generate", h, [&](const fs::path& dir) {
      GenerateSessions(g, dir);
      std::string text = "generated in-process (source " + g.source + ", seed " +
                         std::to_string(g.seed) + ", " + std::to_string(g.strides) +
                         " strides" + (g.sim_config.empty() ? "" : ", base " + g.sim_config.string()) +
                         "):\n";
      for (const auto& s : ListSessions(dir)) text += "  " + s.filename().string() + "\n";
      r.Log(dir, text);
    });
    if (listed_sessions.empty()) sessions = ListSessions(o.out_dir / "generate");
    sessions_hash = h;
  }
  {
    std::string acc = sessions_hash;
    for (const auto& s : listed_sessions) acc += s.string() + "=" + HashPath(s) + ";";
    sessions_hash = datasets::Fnv1a64Hex(acc);
  }

  // fit_lut
  std::string lut_hash;
  fs::path lut_json;
  if (fit) {
    std::string acc = version + "fit_lut\n" + TableText(fit);
    for (const auto& s : sweeps) acc += HashPath(s) + ";";
    lut_hash = datasets::Fnv1a64Hex(acc);
    lut_json = o.out_dir / "fit_lut" / "out" / "lut.json";
    r.Stage("fit_lut", lut_hash, [&](const fs::path& dir) {
      std::vector<std::string> a{"fit-lut"};
      for (const auto& s : sweeps) a.push_back(s.string());
      a.insert(a.end(), {"--out", (dir / "out").string()});
      if (fit->contains("grid")) a.insert(a.end(), {"--grid", Value<std::string>(*fit, "grid", job, "fit_lut", "")});
      if (fit->contains("robust")) a.insert(a.end(), {"--robust", Value<std::string>(*fit, "robust", job, "fit_lut", "")});
      r.Exec(dir, a);
    });
  }

  // analyze
  std::string analyze_hash, compare_hash;
  if (ana || (gen && (cmp || tun))) {
    const std::string h = analyze_hash = datasets::Fnv1a64Hex(version + "analyze\n" + TableText(ana) + sessions_hash);
    r.Stage("analyze", h, [&](const fs::path& dir) {
      for (const auto& s : sessions) {
        std::vector<std::string> a{"analyze", s.string(), "--out", (dir / s.filename()).string()};
        if (no_stability) a.push_back("--no-stability");
        r.Exec(dir, a);
      }
    });
  }

  // compare
  if (cmp) {
    const std::string h = compare_hash = datasets::Fnv1a64Hex(version + "compare\n" + TableText(cmp) + sessions_hash);
    r.Stage("compare", h, [&](const fs::path& dir) {
      std::vector<std::string> a{"compare"};
      std::vector<std::string> base;
      for (const auto& s : sessions) {
        if (IsTibiaSession(s)) {
          base.insert(base.end(), {"--baseline", s.string()});
        } else {
          a.push_back(s.string());
        }
      }
      a.insert(a.end(), base.begin(), base.end());
      a.insert(a.end(), {"--out", (dir / "out").string(), "--quiet"});
      if (cmp->contains("alpha")) {
        a.insert(a.end(), {"--alpha", FormatNumber(Value<double>(*cmp, "alpha", job, "compare", 0.01))});
      }
      r.Exec(dir, a);
    });
  }

  // tune
  std::string tune_hash;
  const fs::path tune_out = o.out_dir / "tune" / "out";
  if (tun) {
    toml::table t = *tun;
    if (!t.contains("source")) t.insert("source", "logged");
    const std::string source = t["source"].value_or(std::string());
    if (source == "logged") {
      toml::table logged;
      toml::array list;
      if (const toml::table* l = t["logged"].as_table(); l != nullptr && l->contains("sessions")) {
        for (const auto& p : PathList(*l, "sessions", job, "tune.logged")) list.push_back(p.string());
      } else {
        for (const auto& p : sessions) list.push_back(p.string());
      }
      logged.insert("sessions", list);
      t.insert_or_assign("logged", logged);
    }
    if (!t.contains("terrains") && gen) {
      toml::array terr;
      for (double k : g.terrains_kn_per_m) terr.push_back(FormatNumber(k));
      t.insert("terrains", terr);
    }
    const std::string text = TableText(&t) + "\n";
    tune_hash = datasets::Fnv1a64Hex(version + "tune\n" + text + sessions_hash);
    r.Stage("tune", tune_hash, [&](const fs::path& dir) {
      datasets::WriteFileAtomic(dir / "job.toml", text);
      r.Exec(dir, {"tune", (dir / "job.toml").string(), "--out", tune_out.string(), "--quiet"});
    });
  }

  // export
  std::string export_hash;
  if (exp) {
    export_hash = datasets::Fnv1a64Hex(version + "export\n" + TableText(exp) + tune_hash + lut_hash);
    r.Stage("export", export_hash, [&](const fs::path& dir) {
      const std::string ext = format == "bin" ? ".bin" : format == "json" ? ".json" : ".h";
      std::vector<fs::path> params;
      for (const auto& e : fs::directory_iterator(tune_out)) {
        const std::string n = e.path().filename().string();
        if (n.rfind("params", 0) == 0 && e.path().extension() == ".json") params.push_back(e.path());
      }
      std::sort(params.begin(), params.end());
      if (params.empty()) throw std::runtime_error("stage export: tune wrote no params*.json in " + tune_out.string());
      for (const auto& p : params) {
        std::vector<std::string> a{"export"};
        if (!lut_json.empty()) {
          a.insert(a.end(), {lut_json.string(), "--params", p.string()});
        } else {
          a.push_back(p.string());
        }
        a.insert(a.end(), {"--format", format, "--out", (dir / (p.stem().string() + ext)).string(),
                           "--tuning", (tune_out / "result.json").string()});
        if (exp->contains("subject")) a.insert(a.end(), {"--subject", Value<std::string>(*exp, "subject", job, "export", "")});
        if (exp->contains("set_id")) a.insert(a.end(), {"--set-id", std::to_string(Value<int64_t>(*exp, "set_id", job, "export", 0))});
        if (exp->contains("generation")) a.insert(a.end(), {"--generation", std::to_string(Value<int64_t>(*exp, "generation", job, "export", 0))});
        r.Exec(dir, a, dir / (p.stem().string() + ".export.txt"));
      }
    });
  }

  // push
  if (psh) {
    const std::string h = datasets::Fnv1a64Hex(version + "push\n" + TableText(psh) + export_hash);
    r.Stage("push", h, [&](const fs::path& dir) {
      const std::string iface = Value<std::string>(*psh, "iface", job, "push", "sim");
      const bool log = Value<bool>(*psh, "log", job, "push", true);
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(o.out_dir / "export")) {
        const std::string ext = e.path().extension().string();
        if ((ext == ".bin" || ext == ".json" || ext == ".h") && e.path().filename().string().rfind("params", 0) == 0) {
          files.push_back(e.path());
        }
      }
      std::sort(files.begin(), files.end());
      for (const auto& f : files) {
        std::vector<std::string> a{"push", f.string(), "--iface", iface, "--quiet"};
        if (psh->contains("node")) a.insert(a.end(), {"--node", std::to_string(Value<int64_t>(*psh, "node", job, "push", 1))});
        if (Value<bool>(*psh, "fd", job, "push", false)) a.push_back("--fd");
        if (log) a.insert(a.end(), {"--log", (dir / (f.stem().string() + ".candump.log")).string()});
        r.Exec(dir, a, dir / (f.stem().string() + ".push.txt"));
      }
    });
  }

  // report (reports/; skipped when this build has no report command)
  if (rep) {
    const std::string h = datasets::Fnv1a64Hex(version + "report\n" + TableText(rep) + analyze_hash +
                                               compare_hash + lut_hash + tune_hash);
    const bool available = o.report_available;
    if (!available) {
      if (o.print) o.print("report: skipped (this ankletune has no report command)");
    } else {
      r.Stage("report", h, [&](const fs::path& dir) {
        std::vector<std::string> a{"report"};
        if (!analyze_hash.empty()) {
          for (const auto& s : sessions) a.push_back((o.out_dir / "analyze" / s.filename()).string());
        }
        if (!compare_hash.empty()) a.push_back((o.out_dir / "compare" / "out").string());
        if (!lut_hash.empty()) a.push_back((o.out_dir / "fit_lut" / "out").string());
        if (!tune_hash.empty()) a.push_back(tune_out.string());
        if (a.size() == 1) throw std::runtime_error("stage report: no results to report on");
        a.insert(a.end(), {"--out", (dir / "out").string()});
        if (rep->contains("title")) a.insert(a.end(), {"--title", Value<std::string>(*rep, "title", job, "report", "")});
        if (rep->contains("alpha")) a.insert(a.end(), {"--alpha", FormatNumber(Value<double>(*rep, "alpha", job, "report", 0.01))});
        r.Exec(dir, a);
      });
    }
  }

  // summary
  if (tun) {
    const std::string h = datasets::Fnv1a64Hex(version + "summary\n" + tune_hash);
    r.Stage("summary", h, [&](const fs::path& dir) {
      const nlohmann::json result = nlohmann::json::parse(datasets::ReadFile(tune_out / "result.json"));
      datasets::WriteFileAtomic(dir / "summary.md", Summary(result));
      r.Log(dir, "summary.md written in-process from " + (tune_out / "result.json").string() + "\n");
    });
  }
  return r.outcomes();
}

}  // namespace ankletune::app
