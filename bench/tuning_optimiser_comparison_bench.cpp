// The project's trust-region search against NLopt's BOBYQA, COBYLA, SBPLX
// and CRS2 (and, through `serve`, CMA-ES driven from Python) on the
// walker-shaped synthetic problems (tuning/synthetic_problems.h) at equal
// rollout budgets. Every optimiser sees the same cost, the same unit-box
// bounds and start, the same common random numbers and the same number of
// rollouts (one per seed of each evaluation). A run's score is the true
// regret of the point it returns (the fall penalty if that point is
// infeasible) and its distance to the optimum.
//
// Protocol (BENCHMARKS.md): noise stream s evaluates every point with the
// same seeds, seeds 64 s … of DrawTuningSeeds(seed_key) (tuning_seeds.h).
//   hash noise:   1 seed per evaluation, budget B = B evaluations; the noise
//                 of two points is independent, so more evaluations average it.
//   smooth noise: B / 20 seeds per evaluation, 20 evaluations; one seed's
//                 field is a fixed bias under common random numbers (the
//                 minimiser of g + σ ε_seed is not x*, however many points are
//                 asked), so the budget buys seeds, whose mean field has
//                 variance 1/seeds: the regret of the noisy cost's own minimiser
//                 falls as 1/B.
//
//   tuning_optimiser_comparison_bench run [--streams 20] [--budgets 20,40,80]
//       [--optimisers trust_region,bobyqa,cobyla,sbplx,crs2,floor] [--noise hash,smooth]
//       [--sd 0.05] [--correlation 0.2] [--seed-key 23] [--problems valley2,…]
//       [--shard i/m]  → JSON lines
//   tuning_optimiser_comparison_bench serve PROBLEM NOISE STREAM BUDGET [--sd] [--correlation]
//       [--seed-key] a line protocol for an optimiser in another process
//       (bench/optimiser_comparison.py): first line out: {"n", "start", "budget",
//       "evaluations"} (unit box [0, 1]^n); then per line in "eval u0 … un-1" → the
//       noisy cost, "final u0 … un-1" → the run's JSON line, then exit.
//
// bench/optimiser_comparison.py runs both and writes the table into BENCHMARKS.md.
#include <nlopt.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tuning/synthetic_problems.h"
#include "tuning/trust_region.h"
#include "tuning/tuning_seeds.h"

namespace {

using namespace ankletune::tuning;
using Vec = std::vector<double>;
using nlohmann::json;

// Evaluations of a smooth-noise run, whatever its budget (see the protocol).
constexpr int kSmoothEvaluations = 20;
constexpr int kSeedsPerStream = 64;

int SeedsPerEvaluation(const std::string& noise, int budget) {
  return noise == "smooth" ? std::max(1, budget / kSmoothEvaluations) : 1;
}

// Stream s's common random numbers: seeds 64 s … of the key's list, so
// streams never share a seed and a larger budget's seeds extend a smaller one's.
std::vector<uint64_t> StreamSeeds(uint64_t key, int stream, int count) {
  if (count > kSeedsPerStream) throw std::invalid_argument("more than 64 seeds per evaluation");
  return DrawTuningSeeds(key, count, kSeedsPerStream * stream);
}

struct Setup {
  int streams = 20;
  std::vector<int> budgets{20, 40, 80};
  std::vector<std::string> optimisers{"trust_region", "bobyqa", "cobyla", "sbplx", "crs2"};
  std::vector<std::string> noises{"hash", "smooth"};
  std::vector<std::string> problems;  // empty: all
  double sd = 0.05;
  double correlation = 0.2;
  uint64_t seed_key = 23;
  // Ipopt's linear solver (MUMPS) is not thread-safe: parallel runs are
  // separate processes, each taking every `shards`-th job.
  int shard = 0, shards = 1;
};

SyntheticNoiseOptions NoiseOf(const Setup& s, const std::string& noise) {
  SyntheticNoiseOptions o;
  o.sd = s.sd;
  o.correlation = noise == "smooth" ? s.correlation : 0.0;
  return o;
}

// A cost that counts rollouts (one per seed) and refuses to exceed the budget.
class BudgetedCost {
 public:
  BudgetedCost(const SyntheticProblem& p, const Setup& s, const std::string& noise, int stream,
               int budget)
      : problem_(p), cost_(MakeProblemCost(p, NoiseOf(s, noise))),
        seeds_(StreamSeeds(s.seed_key, stream, SeedsPerEvaluation(noise, budget))),
        budget_(budget) {}
  double AtUnit(const Vec& u) {
    Vec x = problem_.space.FromUnit(u);
    return Evaluate(x, seeds_).cost;
  }
  Evaluation Evaluate(const Vec& x, const std::vector<uint64_t>& seeds) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (rollouts_ + static_cast<int>(seeds.size()) > budget_) {
        throw std::runtime_error("rollout budget exceeded");
      }
      rollouts_ += static_cast<int>(seeds.size());
    }
    return cost_(x, seeds);
  }
  int rollouts() const { return rollouts_; }
  const std::vector<uint64_t>& seeds() const { return seeds_; }
  int evaluations_allowed() const { return budget_ / static_cast<int>(seeds_.size()); }

 private:
  const SyntheticProblem& problem_;
  CostFunction cost_;
  std::vector<uint64_t> seeds_;
  int budget_;
  int rollouts_ = 0;
  std::mutex mutex_;
};

Vec RunTrustRegion(const SyntheticProblem& p, BudgetedCost* cost) {
  TrustRegionOptions o;
  o.max_evaluations = cost->evaluations_allowed();
  EvaluationStore store;
  const CostFunction f = [cost](const Vec& x, const std::vector<uint64_t>& seeds) {
    return cost->Evaluate(x, seeds);
  };
  return MinimizeNoisyCost(p.space, f, cost->seeds(), {}, o, &store).x;
}

nlopt::algorithm NloptAlgorithm(const std::string& name) {
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  if (name == "cobyla") return nlopt::LN_COBYLA;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  if (name == "crs2") return nlopt::GN_CRS2_LM;
  throw std::invalid_argument("unknown optimiser '" + name + "'");
}

// NLopt in the unit box from the job's start, initial step 0.25 (the
// search's initial radius), no tolerance stop: it may spend the whole budget.
// It returns its best sample (NLopt's answer); a stop by exception returns
// the best sample seen so far.
Vec RunNlopt(const std::string& name, const SyntheticProblem& p, BudgetedCost* cost) {
  const size_t n = p.space.names.size();
  nlopt::opt opt(NloptAlgorithm(name), static_cast<unsigned>(n));
  opt.set_lower_bounds(Vec(n, 0.0));
  opt.set_upper_bounds(Vec(n, 1.0));
  opt.set_maxeval(cost->evaluations_allowed());
  opt.set_xtol_rel(0.0);
  opt.set_ftol_rel(0.0);
  if (name == "crs2") {
    opt.set_population(static_cast<unsigned>(
        std::min<int>(10 * (n + 1), std::max<int>(n + 2, cost->evaluations_allowed() / 2))));
  } else {
    opt.set_initial_step(0.25);
  }
  Vec best_u = p.space.ToUnit(p.space.start);
  double best = std::numeric_limits<double>::infinity();
  struct Ctx {
    BudgetedCost* cost;
    Vec* best_u;
    double* best;
  } ctx{cost, &best_u, &best};
  opt.set_min_objective(
      [](unsigned, const double* u, double*, void* data) {
        auto* c = static_cast<Ctx*>(data);
        const Vec uv(u, u + c->best_u->size());
        const double v = c->cost->AtUnit(uv);
        if (v < *c->best) {
          *c->best = v;
          *c->best_u = uv;
        }
        return v;
      },
      &ctx);
  Vec u = best_u;
  double f = 0.0;
  try {
    opt.optimize(u, f);
  } catch (const std::exception&) {
    // roundoff-limited or forced stop: the best sample stands
  }
  return p.space.FromUnit(best_u);
}

// The noise floor of smooth noise under common random numbers: the
// minimiser of the very cost every optimiser sees, g + σ ε_seeds (a smooth,
// deterministic function of u), found without a budget: BOBYQA from the
// true optimum and 32 uniform starts, 400 evaluations each, through an
// uncounted copy of the cost. No optimiser that only sees these seeds can
// do better on average; noise averaging predicts its regret falls as
// 1/seeds, i.e. halves from budget to budget.
Vec RunFloor(const SyntheticProblem& p, const Setup& s, const std::string& noise,
             const BudgetedCost& counted) {
  const CostFunction f = MakeProblemCost(p, NoiseOf(s, noise));
  const std::vector<uint64_t> seeds = counted.seeds();
  const size_t n = p.space.names.size();
  struct Ctx {
    const CostFunction* f;
    const SyntheticProblem* p;
    const std::vector<uint64_t>* seeds;
  } ctx{&f, &p, &seeds};
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  Vec best_u = p.optimum_u;
  double best = std::numeric_limits<double>::infinity();
  for (int start = 0; start <= 32; ++start) {
    Vec u = p.optimum_u;
    if (start > 0) {
      for (double& v : u) v = uni(rng);
    }
    nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(n));
    opt.set_lower_bounds(Vec(n, 0.0));
    opt.set_upper_bounds(Vec(n, 1.0));
    opt.set_maxeval(400);
    opt.set_xtol_abs(1e-7);
    opt.set_initial_step(0.05);
    opt.set_min_objective(
        [](unsigned k, const double* x, double*, void* data) {
          auto* c = static_cast<Ctx*>(data);
          const Vec uv(x, x + k);
          return (*c->f)(c->p->space.FromUnit(uv), *c->seeds).cost;
        },
        &ctx);
    double v = 0.0;
    try {
      opt.optimize(u, v);
    } catch (const std::exception&) {
      v = f(p.space.FromUnit(u), seeds).cost;
    }
    if (v < best) {
      best = v;
      best_u = u;
    }
  }
  return p.space.FromUnit(best_u);
}

json Score(const SyntheticProblem& p, const std::string& noise, int stream, int budget,
           const std::string& optimiser, const Vec& x, const BudgetedCost& cost,
           uint64_t seed_key) {
  json j;
  const int rollouts = cost.rollouts();
  j["seed_key"] = seed_key;
  j["seeds"] = cost.seeds();
  j["problem"] = p.name;
  j["noise"] = noise;
  j["stream"] = stream;
  j["budget"] = budget;
  j["optimiser"] = optimiser;
  j["rollouts"] = rollouts;
  j["u"] = p.space.ToUnit(x);
  j["regret"] = Regret(p, x);
  j["distance"] = RangeDistance(p, x);
  j["infeasible"] = p.infeasible(p.space.ToUnit(x));
  return j;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

const SyntheticProblem& ProblemNamed(const std::vector<SyntheticProblem>& ps,
                                     const std::string& name) {
  for (const auto& p : ps) {
    if (p.name == name) return p;
  }
  throw std::invalid_argument("unknown problem '" + name + "'");
}

int Run(const Setup& s) {
  const std::vector<SyntheticProblem> problems = WalkerShapedProblems();
  struct Job {
    const SyntheticProblem* p;
    std::string noise, optimiser;
    int stream, budget;
  };
  std::vector<Job> jobs;
  for (const auto& p : problems) {
    if (!s.problems.empty() &&
        std::find(s.problems.begin(), s.problems.end(), p.name) == s.problems.end()) {
      continue;
    }
    for (const auto& noise : s.noises) {
      for (int budget : s.budgets) {
        for (const auto& o : s.optimisers) {
          for (int k = 0; k < s.streams; ++k) jobs.push_back({&p, noise, o, k, budget});
        }
      }
    }
  }
  for (size_t i = s.shard; i < jobs.size(); i += s.shards) {
    const Job& jb = jobs[i];
    BudgetedCost cost(*jb.p, s, jb.noise, jb.stream, jb.budget);
    const Vec x = jb.optimiser == "trust_region" ? RunTrustRegion(*jb.p, &cost)
                  : jb.optimiser == "floor"      ? RunFloor(*jb.p, s, jb.noise, cost)
                                                 : RunNlopt(jb.optimiser, *jb.p, &cost);
    std::cout << Score(*jb.p, jb.noise, jb.stream, jb.budget, jb.optimiser, x, cost, s.seed_key)
                     .dump()
              << "\n" << std::flush;
  }
  return 0;
}

int Serve(const Setup& s, const std::string& problem, const std::string& noise, int stream,
          int budget) {
  const std::vector<SyntheticProblem> problems = WalkerShapedProblems();
  const SyntheticProblem& p = ProblemNamed(problems, problem);
  BudgetedCost cost(p, s, noise, stream, budget);
  const size_t n = p.space.names.size();
  std::cout << json{{"n", n},
                    {"start", p.space.ToUnit(p.space.start)},
                    {"budget", budget},
                    {"evaluations", cost.evaluations_allowed()}}
                   .dump()
            << "\n" << std::flush;
  for (std::string line; std::getline(std::cin, line);) {
    std::istringstream in(line);
    std::string verb;
    in >> verb;
    Vec u(n);
    for (double& v : u) in >> v;
    if (!in) {
      std::cerr << "serve: expected '" << verb << "' and " << n << " numbers: '" << line << "'\n";
      return 2;
    }
    for (double& v : u) v = std::clamp(v, 0.0, 1.0);
    if (verb == "eval") {
      std::cout.precision(17);
      std::cout << cost.AtUnit(u) << "\n" << std::flush;
    } else if (verb == "final") {
      std::cout << Score(p, noise, stream, budget, "cmaes", p.space.FromUnit(u), cost, s.seed_key)
                       .dump()
                << "\n" << std::flush;
      return 0;
    } else {
      std::cerr << "serve: unknown verb '" << verb << "'\n";
      return 2;
    }
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) throw std::invalid_argument("usage: run [options] | serve PROBLEM NOISE STREAM BUDGET");
    Setup s;
    std::vector<std::string> pos;
    for (size_t i = 1; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
        return args[++i];
      };
      if (a == "--streams") s.streams = std::stoi(value());
      else if (a == "--budgets") { s.budgets.clear(); for (auto& b : Split(value())) s.budgets.push_back(std::stoi(b)); }
      else if (a == "--optimisers") s.optimisers = Split(value());
      else if (a == "--noise") s.noises = Split(value());
      else if (a == "--problems") s.problems = Split(value());
      else if (a == "--sd") s.sd = std::stod(value());
      else if (a == "--correlation") s.correlation = std::stod(value());
      else if (a == "--seed-key") s.seed_key = std::stoull(value());
      else if (a == "--shard") {
        const std::string v = value();
        const size_t slash = v.find('/');
        if (slash == std::string::npos) throw std::invalid_argument("--shard expects i/m");
        s.shard = std::stoi(v.substr(0, slash));
        s.shards = std::stoi(v.substr(slash + 1));
        if (s.shards < 1 || s.shard < 0 || s.shard >= s.shards) {
          throw std::invalid_argument("--shard i/m needs 0 <= i < m");
        }
      }
      else pos.push_back(a);
    }
    if (args[0] == "run") return Run(s);
    if (args[0] == "serve" && pos.size() == 4) {
      return Serve(s, pos[0], pos[1], std::stoi(pos[2]), std::stoi(pos[3]));
    }
    throw std::invalid_argument("usage: run [options] | serve PROBLEM NOISE STREAM BUDGET");
  } catch (const std::exception& e) {
    std::cerr << "tuning_optimiser_comparison_bench: " << e.what() << "\n";
    return 2;
  }
}
